"""A 6-DOF 3D mouse (3Dconnexion SpaceMouse) as operator input, through the optional
``pyspacemouse`` package; without the package or the device, a clear error."""

from __future__ import annotations

from smart.operator.errors import OperatorInputError
from smart.operator.sample import NO_INPUT, OperatorSample

BUTTON_EVENTS = ("confirm", "pause")  # left and right buttons


class SpaceMouseInput:
    """Axes straight from the device (already in [-1, 1]); buttons are events."""

    def __init__(self, device) -> None:
        self._device = device
        self._buttons = [0, 0]

    @classmethod
    def open(cls) -> SpaceMouseInput:
        try:
            import pyspacemouse  # type: ignore[import-not-found]
        except ImportError:
            raise OperatorInputError(
                "a 3D mouse needs the optional package pyspacemouse: pip install 'smart-tasks[spacemouse]'"
            ) from None
        try:
            device = pyspacemouse.open()
        except Exception as err:  # the library raises several kinds for a missing device
            raise OperatorInputError(f"cannot open the 3D mouse: {err}") from None
        if not device:
            raise OperatorInputError("no 3D mouse is attached (or it is in use by another program)")
        return cls(device if hasattr(device, "read") else pyspacemouse)

    def poll(self, t_s: float) -> OperatorSample:
        s = self._device.read()
        axes = (s.x, s.y, s.z, s.roll, s.pitch, s.yaw)
        buttons = list(getattr(s, "buttons", [0, 0]))[:2]
        pressed = tuple(
            e for e, now, was in zip(BUTTON_EVENTS, buttons, self._buttons, strict=False) if now and not was
        )
        self._buttons = buttons
        if not any(axes) and not pressed:
            return NO_INPUT
        return OperatorSample(tuple(float(a) for a in axes), pressed)  # type: ignore[arg-type]

    def close(self) -> None:
        close = getattr(self._device, "close", None)
        if close is not None:
            close()
