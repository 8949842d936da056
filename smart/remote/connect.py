"""Where a served cell is, and the task side's connection to it."""

from __future__ import annotations

from dataclasses import dataclass, field

from smart.cells import CellSpec
from smart.links.shim import Impairment
from smart.links.zenoh_wire import TlsFiles
from smart.remote.client import RemoteCell


@dataclass(frozen=True)
class Remote:
    """Where a served cell listens (a Zenoh endpoint, e.g. ``tcp/127.0.0.1:7447``), the impairment
    added to what comes from it (to try a link), ``insecure``: connect beyond loopback without
    TLS, and ``tls``: the certificates of a ``tls/...`` endpoint."""

    endpoint: str
    impairment: Impairment = field(default_factory=Impairment)
    insecure: bool = False
    tls: TlsFiles | None = None


def connect_cell(spec: CellSpec, remote: Remote, *, task: str = "") -> RemoteCell:
    """The cell ``spec`` describes, served at ``remote.endpoint`` (`smart serve`), for ``task``."""
    return RemoteCell(
        spec,
        remote.endpoint,
        task=task,
        impairment=remote.impairment,
        insecure=remote.insecure,
        tls=remote.tls,
    )
