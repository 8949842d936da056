"""Editor support for ``.task`` files: a language server (`serve`, run by ``smart lsp``)."""


def serve() -> None:
    """Answer an LSP client on standard input and output until it exits."""
    from tasklang.lsp.server import serve as run

    run()


__all__ = ["serve"]
