"""A module kind of one's own, from the template: DAMPER (`damper`, `damper_kernel`)."""

from .damper import Damper, DamperConstants

__all__ = ["Damper", "DamperConstants"]
