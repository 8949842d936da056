"""The one gravity of every cell: what pybullet's world is set to, and what every model, check
and payload share assumes (a real cell's differs a little from it, as a perturbed run's does:
`smart.perturbation`)."""

from __future__ import annotations

import numpy as np

G_MPS2 = 9.81
G_W = np.array([0.0, 0.0, -G_MPS2])  # world axes, z up
G_W.setflags(write=False)

__all__ = ["G_MPS2", "G_W"]
