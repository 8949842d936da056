"""The network's links: what joins two ports (`LinkSpec`), the delay line that carries their
waves (`DelayLine`), and the impairments a fault puts on one (`FaultyLine`)."""

from smart.links.impairment import FaultyLine, LinkImpairment, LinkMode
from smart.links.link import DelayLine, LinkSpec

__all__ = ["DelayLine", "FaultyLine", "LinkImpairment", "LinkMode", "LinkSpec"]
