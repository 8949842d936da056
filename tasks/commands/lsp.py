"""`smart lsp`: the .task language server, for editors (VS Code, Neovim, any LSP client)."""

from __future__ import annotations

import argparse


def run(args: argparse.Namespace) -> int:
    from tasklang.lsp import serve

    serve()
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "lsp",
        help="the .task language server over stdio (started by an editor, not by hand)",
        description="Speak the Language Server Protocol on standard input and output: diagnostics "
        "as you type (every error smart check finds), hover, go to definition, references, "
        "completion, outline, rename and formatting. Editors start it: see the README for VS Code "
        "and Neovim. It opens no network port.",
    )
    p.set_defaults(func=run)
