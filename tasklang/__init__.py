"""The ``.task`` language (Lark grammar, AST, checks).  Not built yet: see the project issues."""

__all__: list[str] = []
