"""The network's links: what joins two ports (`LinkSpec`), the delay line that carries their
waves (`DelayLine`), the impairments a fault puts on one (`FaultyLine`), and a link cut in two
whose halves run in two processes (`WireEnd` at each end of a `Wire`: `zenoh_wire` carries it
over Zenoh, `shim` makes it worse on purpose)."""

from smart.links.impairment import FaultyLine, LinkImpairment, LinkMode
from smart.links.link import DelayLine, LinkSpec
from smart.links.wire import Wire, WireConstants, WireEnd, WireError

__all__ = [
    "DelayLine",
    "FaultyLine",
    "LinkImpairment",
    "LinkMode",
    "LinkSpec",
    "Wire",
    "WireConstants",
    "WireEnd",
    "WireError",
]
