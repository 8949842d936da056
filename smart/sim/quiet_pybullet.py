"""pybullet, imported without the build-time banner it writes to stderr."""

from __future__ import annotations

import os


def _import_quietly():
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            import pybullet
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    return pybullet


pb = _import_quietly()
