"""How quickly the editor hears of a change: a real LSP client (pygls) drives `smart lsp`,
changes a document and times each change until its diagnostics arrive."""

from __future__ import annotations

import asyncio
import os
import subprocess
import sys
import time
from pathlib import Path

from lsprotocol import types as lsp
from pygls.lsp.client import LanguageClient


def diagnostics_latency_ms(path: Path, changes: int = 20, env: dict[str, str] | None = None) -> list[float]:
    """Milliseconds from each change of ``path``'s text (a duration edited, then put back) to
    the server's diagnostics for it, the server warm (the document opened and checked once)."""
    return asyncio.run(_latencies(path, changes, env))


async def _latencies(path: Path, changes: int, env: dict[str, str] | None) -> list[float]:
    client = LanguageClient("smart-bench", "1")
    arrived: dict[int, float] = {}
    seen = asyncio.Event()

    @client.feature(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    def _published(params: lsp.PublishDiagnosticsParams) -> None:
        arrived[params.version or 0] = time.perf_counter()
        seen.set()

    await client.start_io(sys.executable, "-m", "tasks.cli", "lsp", env=env or dict(os.environ))
    await client.initialize_async(lsp.InitializeParams(capabilities=lsp.ClientCapabilities()))
    client.initialized(lsp.InitializedParams())
    uri, text = path.resolve().as_uri(), path.read_text()
    edited = text.replace(" in 2 s", " in 2.5 s", 1) if " in 2 s" in text else text + "\n"
    client.text_document_did_open(lsp.DidOpenTextDocumentParams(lsp.TextDocumentItem(uri, "task", 1, text)))
    await _wait(seen)
    out = []
    for version in range(2, changes + 2):
        seen.clear()
        sent = time.perf_counter()
        change = lsp.TextDocumentContentChangeWholeDocument(text=edited if version % 2 else text)
        client.text_document_did_change(
            lsp.DidChangeTextDocumentParams(
                lsp.VersionedTextDocumentIdentifier(uri=uri, version=version), [change]
            )
        )
        while version not in arrived:
            await _wait(seen)
            seen.clear()
        out.append((arrived[version] - sent) * 1e3)
    await client.shutdown_async(None)
    client.exit(None)
    await client.stop()
    return out


async def _wait(event: asyncio.Event) -> None:
    await asyncio.wait_for(event.wait(), timeout=60)


def python_start_ms(runs: int = 5) -> list[float]:
    """Wall milliseconds of Python starting and doing nothing (``python -c pass``): what any
    command of ours costs before it starts, on this machine."""
    out = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], capture_output=True, check=True)
        out.append((time.perf_counter() - start) * 1e3)
    return out


def check_command_ms(path: Path, runs: int = 5) -> list[float]:
    """Wall milliseconds of the whole ``smart check FILE`` command (Python's start included)."""
    out = []
    for _ in range(runs):
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "tasks.cli", "check", str(path)], capture_output=True)
        out.append((time.perf_counter() - start) * 1e3)
        if done.returncode != 0:
            raise RuntimeError(done.stderr.decode(errors="replace"))
    return out
