"""The task sequence controller on ``transitions``.  Not built yet: see the project issues."""

__all__: list[str] = []
