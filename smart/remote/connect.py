"""Where a served cell is, and the task side's connection to it."""

from __future__ import annotations

from dataclasses import dataclass, field

from smart.cells import CellSpec
from smart.links.shim import Impairment
from smart.remote.client import RemoteCell


@dataclass(frozen=True)
class Remote:
    """Where a served cell listens (a Zenoh endpoint, e.g. ``tcp/127.0.0.1:7447``), the impairment
    added to the waves that come from it (to try a link), and ``insecure``: connect beyond
    loopback without TLS."""

    endpoint: str
    impairment: Impairment = field(default_factory=Impairment)
    insecure: bool = False


def connect_cell(spec: CellSpec, remote: Remote, *, task: str = "") -> RemoteCell:
    """The cell ``spec`` describes, served at ``remote.endpoint`` (`smart serve`), for ``task``."""
    return RemoteCell(
        spec, remote.endpoint, task=task, impairment=remote.impairment, insecure=remote.insecure
    )
