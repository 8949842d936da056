"""`Wire`s over Zenoh: one session a process, two key expressions a wire (one a direction).

Loopback only unless asked: an endpoint whose host is not a loopback address needs TLS
(``tls/HOST:PORT`` and its certificates) or ``insecure=True``, which says what it exposes.
Multicast scouting is off: a session meets only the endpoints it is given.
"""

from __future__ import annotations

import ipaddress
import json
import queue
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from smart.links.wire import WireError

KEY = "smart/wire"  # <KEY>/<wire name>/<to task | to robot>


def _host(endpoint: str) -> str:
    proto, _, address = endpoint.partition("/")
    if not address or proto not in ("tcp", "udp", "tls", "quic"):
        raise WireError(
            f"endpoint '{endpoint}' is not PROTO/HOST:PORT (e.g. tcp/127.0.0.1:7447, tls/localhost:7447)"
        )
    return address.rpartition(":")[0].strip("[]")


def _loopback(host: str) -> bool:
    if host == "localhost":
        return True
    with suppress(ValueError):
        return ipaddress.ip_address(host).is_loopback
    return False


@dataclass(frozen=True)
class TlsFiles:
    """PEM files for a TLS endpoint: ``ca`` the authority that signed the other side's
    certificate, ``cert`` and ``key`` this side's.  A listener needs ``cert`` and ``key``; with
    ``ca`` too it asks every client for a certificate signed by it (mutual TLS).  A client needs
    ``ca``; with ``cert`` and ``key`` it can show one."""

    ca: str | None = None
    cert: str | None = None
    key: str | None = None

    def settings(self, listen: bool) -> dict:
        """Zenoh's ``transport/link/tls`` settings for this side."""
        for name in ("ca", "cert", "key"):
            path = getattr(self, name)
            if path is not None and not Path(path).is_file():
                raise WireError(f"TLS {name} file '{path}' does not exist")
        if (self.cert is None) != (self.key is None):
            raise WireError("TLS needs a certificate and its key together (--tls-cert and --tls-key)")
        if listen and self.cert is None:
            raise WireError("listening on tls/... needs this side's --tls-cert and --tls-key")
        if not listen and self.ca is None:
            raise WireError(
                "connecting to tls/... needs --tls-ca, the authority that signed the cell's certificate"
            )
        side = "listen" if listen else "connect"
        out: dict = {"enable_mtls": self.ca is not None and self.cert is not None}
        if self.ca is not None:
            out["root_ca_certificate"] = str(Path(self.ca).resolve())
        if self.cert is not None:
            out[f"{side}_certificate"] = str(Path(self.cert).resolve())
            out[f"{side}_private_key"] = str(Path(self.key).resolve())
        return out


def open_session(endpoint: str, *, listen: bool, insecure: bool = False, tls: TlsFiles | None = None):
    """A Zenoh session that listens on (or connects to) ``endpoint`` alone.  An address beyond
    loopback is refused unless it is TLS (``tls/HOST:PORT`` with ``tls``'s certificates) or
    ``insecure``."""
    import zenoh

    host = _host(endpoint)
    secure = endpoint.startswith("tls/")
    if not _loopback(host) and not secure and not insecure:
        raise WireError(
            f"endpoint '{endpoint}' is reachable beyond this machine: use tls/{host}:PORT with "
            "certificates, or --insecure to expose the cell's waves unencrypted to that network"
        )
    if secure and tls is None:
        tls = TlsFiles()  # says what is missing
    conf = zenoh.Config()
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("listen/endpoints" if listen else "connect/endpoints", json.dumps([endpoint]))
    if secure and tls is not None:
        conf.insert_json5("transport/link/tls", json.dumps(tls.settings(listen)))
    try:
        return zenoh.open(conf)
    except Exception as err:  # zenoh raises its own ZError
        raise WireError(f"cannot {'listen on' if listen else 'connect to'} {endpoint}: {err}") from None


class ZenohWire:
    """One end of wire ``name``: it publishes toward the other side and reads what comes back."""

    def __init__(self, session, name: str, *, task_side: bool) -> None:
        mine, theirs = ("to-robot", "to-task") if task_side else ("to-task", "to-robot")
        self._inbox: queue.SimpleQueue[bytes] = queue.SimpleQueue()
        self._pub = session.declare_publisher(f"{KEY}/{name}/{mine}")
        self._sub = session.declare_subscriber(
            f"{KEY}/{name}/{theirs}", lambda sample: self._inbox.put(sample.payload.to_bytes())
        )

    def send(self, message: np.ndarray) -> None:
        self._pub.put(np.ascontiguousarray(message, dtype=np.float64).tobytes())

    def receive(self, timeout_s: float | None) -> np.ndarray | None:
        try:
            data = self._inbox.get(timeout=timeout_s) if timeout_s else self._inbox.get_nowait()
        except queue.Empty:
            return None
        return np.frombuffer(data, dtype=np.float64)

    def close(self) -> None:
        self._sub.undeclare()
        self._pub.undeclare()
