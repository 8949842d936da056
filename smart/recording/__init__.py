"""A run's recording for Rerun: what the run logs (`Recorder`, in the run's process), the
process that writes it (`process`, with `sink` and the cell's 3D `scene`), what the two agree
on (`cadence`), and the signals read where they are kept (`taps`).  Names are imported on
first use: the recording's own process starts with only what it needs."""

from typing import TYPE_CHECKING

from smart.lazy import lazy_names

if TYPE_CHECKING:
    from smart.recording.cadence import ANIMATE_EVERY, SLOW_EVERY
    from smart.recording.recorder import Recorder, RecordingError, viewer_unavailable

_WHERE = {
    **{name: "smart.recording.recorder" for name in ("Recorder", "RecordingError", "viewer_unavailable")},
    **{name: "smart.recording.cadence" for name in ("ANIMATE_EVERY", "SLOW_EVERY")},
}
__getattr__, __dir__ = lazy_names(__name__, _WHERE)
__all__ = ["ANIMATE_EVERY", "SLOW_EVERY", "Recorder", "RecordingError", "viewer_unavailable"]
