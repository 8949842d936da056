"""The ideal-robot scenes of `smart.tools.scenes` double as test fixtures."""

from smart.tools.scenes import DOWN, Scene, arm_at, beam_scene, puma_model, rotz

__all__ = ["DOWN", "Scene", "arm_at", "beam_scene", "puma_model", "rotz"]
