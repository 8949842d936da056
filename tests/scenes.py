"""The demo scenes double as test fixtures."""

from smart.demo_scene import DOWN, Scene, arm_at, beam_scene, puma_model, rotz

__all__ = ["DOWN", "Scene", "arm_at", "beam_scene", "puma_model", "rotz"]
