"""`smart lsp` end to end: a real LSP client (pytest-lsp) talks to the server over stdio."""

import os
import sys
from pathlib import Path

import pytest_lsp
from lsprotocol import types as lsp
from pytest_lsp import ClientServerConfig, LanguageClient, client_capabilities

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}

TASK = """\
use cell sandia
resource bin
object beam {
    box 1.2 x 0.1 x 0.1 m  mass 20 kg  at (1.3, 0.19, 0.85)
    grip left at (-0.45, 0, 0.05) facing down
    grip right at (0.45, 0, 0.05) facing down
}
pose over = (1.4, 0.19, 1.05)
initial state reach {
    uses bin
    puma_a move to beam.left above 0.1 m in 2 s
    puma_b move to over in 2 s
    when all done -> grip_it
    after 10 s -> failed
}
state grip_it { puma_a grip beam.left  puma_b grip beam.right  when all grasped -> done_ok }
final success state done_ok { all hold }
final failure state failed { all hold }
"""


@pytest_lsp.fixture(
    config=ClientServerConfig(server_command=[sys.executable, "-m", "tasks.cli", "lsp"], server_env=ENV)
)
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(
        lsp.InitializeParams(capabilities=client_capabilities("visual-studio-code"), root_uri=ROOT.as_uri())
    )
    yield
    await lsp_client.shutdown_session()


def _pos(text: str, needle: str, nth: int = 0, offset: int = 0) -> lsp.Position:
    """Where the ``nth`` ``needle`` starts in ``text`` (plus ``offset`` characters)."""
    at = -1
    for _ in range(nth + 1):
        at = text.index(needle, at + 1)
    line = text.count("\n", 0, at)
    return lsp.Position(line=line, character=at - (text.rfind("\n", 0, at) + 1) + offset)


async def _open(client: LanguageClient, path: Path, text: str) -> str:
    uri = path.as_uri()
    client.text_document_did_open(
        lsp.DidOpenTextDocumentParams(lsp.TextDocumentItem(uri=uri, language_id="task", version=1, text=text))
    )
    await client.wait_for_notification(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    return uri


async def _change(client: LanguageClient, uri: str, text: str, version: int) -> None:
    client.text_document_did_change(
        lsp.DidChangeTextDocumentParams(
            lsp.VersionedTextDocumentIdentifier(uri=uri, version=version),
            [lsp.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )
    await client.wait_for_notification(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)


def _range(text: str, needle: str, nth: int = 0) -> lsp.Range:
    start = _pos(text, needle, nth)
    return lsp.Range(start=start, end=lsp.Position(line=start.line, character=start.character + len(needle)))


async def test_diagnostics_appear_at_the_misspelt_name_and_clear_when_it_is_fixed(client, tmp_path):
    uri = await _open(client, tmp_path / "job.task", TASK)
    assert list(client.diagnostics[uri]) == []
    broken = TASK.replace("-> grip_it", "-> grip_itt")
    await _change(client, uri, broken, 2)
    found = {d.message: d for d in client.diagnostics[uri]}
    d = found["unknown state 'grip_itt'; did you mean 'grip_it'?"]
    assert d.range == _range(broken, "grip_itt")
    assert d.severity == lsp.DiagnosticSeverity.Error
    assert found["state 'grip_it' cannot be reached from the initial state 'reach'"].range.start == _pos(
        broken, "state grip_it"
    )
    await _change(client, uri, TASK, 3)
    assert list(client.diagnostics[uri]) == []


async def test_a_syntax_error_and_an_unreachable_pose_are_reported_with_their_ranges(client, tmp_path):
    uri = await _open(
        client, tmp_path / "job.task", TASK.replace("in 2 s\n    puma_b", "in 2 s s\n    puma_b")
    )
    (d,) = client.diagnostics[uri]
    assert d.message.startswith("unexpected")
    far = TASK.replace("pose over = (1.4, 0.19, 1.05)", "pose over = (4.0, 0.19, 1.05)")
    await _change(client, uri, far, 2)
    (d,) = client.diagnostics[uri]
    assert d.message.startswith("puma_b cannot reach 'over' at (4.000, 0.190, 1.050) m")
    assert d.range.start == _pos(far, "puma_b move")
    assert d.range.end == _pos(far, "puma_b move to over in 2 s", offset=len("puma_b move to over in 2 s"))


async def test_hover_tells_a_robot_a_pose_an_object_a_state_and_a_quantity(client, tmp_path):
    uri = await _open(client, tmp_path / "job.task", TASK)

    async def hover(needle: str, nth: int = 0) -> str:
        h = await client.text_document_hover_async(
            lsp.HoverParams(lsp.TextDocumentIdentifier(uri=uri), _pos(TASK, needle, nth, offset=1))
        )
        assert h is not None, needle
        return h.contents.value

    assert (await hover("puma_a")).startswith(
        "**robot** `puma_a`: puma760, 6 joints (j1, j2, j3, j4, j5, j6), payload 20 kg"
    )
    pose = await hover("over", 1)
    assert "tool at (1.400, 0.190, 1.050) m facing down" in pose
    assert "reached by puma_b, par_a, par_b" in pose
    beam = await hover("beam")
    assert "box 1.2 x 0.1 x 0.1 m, 20 kg (weight 196 N)" in beam and "grips: left, right" in beam
    state = await hover("grip_it", 1)
    assert state.startswith("**state** `grip_it`: entered from reach") and "when all grasped" in state
    assert await hover("10 s") == "a duration: 10 s = 10 s"
    assert await hover("0.1 m") == "a length: 0.1 m = 0.1 m"


async def test_definition_and_references_of_a_state_a_pose_and_a_grip(client, tmp_path):
    uri = await _open(client, tmp_path / "job.task", TASK)
    doc = lsp.TextDocumentIdentifier(uri=uri)
    found = await client.text_document_definition_async(lsp.DefinitionParams(doc, _pos(TASK, "sandia")))
    assert found.uri.endswith("smart/cells/sandia.toml"), "a cell's name opens its cell file"
    found = await client.text_document_definition_async(lsp.DefinitionParams(doc, _pos(TASK, "grip_it")))
    assert found.range == _range(TASK, "grip_it", 1)  # the declaration, from the transition
    found = await client.text_document_definition_async(lsp.DefinitionParams(doc, _pos(TASK, "left", 1)))
    assert found.range == _range(TASK, "left", 0)  # the grip point on the object
    refs = await client.text_document_references_async(
        lsp.ReferenceParams(
            text_document=doc,
            position=_pos(TASK, "over", 1),
            context=lsp.ReferenceContext(include_declaration=True),
        )
    )
    assert sorted((r.range.start.line, r.range.start.character) for r in refs) == sorted(
        [(_pos(TASK, "over", 0).line, 5), (_pos(TASK, "over", 1).line, _pos(TASK, "over", 1).character)]
    )
    refs = await client.text_document_references_async(
        lsp.ReferenceParams(
            text_document=doc,
            position=_pos(TASK, "beam"),
            context=lsp.ReferenceContext(include_declaration=False),
        )
    )
    assert [r.range for r in refs] == [_range(TASK, "beam", n) for n in (1, 2, 3)]


async def test_completion_offers_states_after_an_arrow_grips_after_a_dot_robots_and_units(client, tmp_path):
    uri = await _open(client, tmp_path / "job.task", TASK)
    doc = lsp.TextDocumentIdentifier(uri=uri)

    async def labels(text: str, version: int) -> set[str]:
        await _change(client, uri, text, version)
        end = text.index("<>")
        line = text.count("\n", 0, end)
        here = lsp.Position(line=line, character=end - (text.rfind("\n", 0, end) + 1))
        await _change(client, uri, text.replace("<>", ""), version + 1)
        result = await client.text_document_completion_async(lsp.CompletionParams(doc, here))
        return {i.label for i in result.items}

    assert await labels(TASK.replace("-> done_ok }", "-> <>}"), 2) == {
        "reach",
        "grip_it",
        "done_ok",
        "failed",
    }
    assert await labels(TASK.replace("grip beam.right", "grip beam.<>"), 4) == {"left", "right"}
    after_brace = await labels(TASK.replace("final failure state failed { all hold }", "state x { <>"), 6)
    assert {"puma_a", "puma_b", "par_a", "coordinate", "carry", "teleop", "all"} <= after_brace
    assert "state" not in after_brace
    assert {"m", "mm", "s", "deg"} <= await labels(TASK.replace("after 10 s", "after 10 <>"), 8)
    top = await labels(TASK + "<>", 10)
    assert {"state", "object", "pose", "initial", "final", "parallel", "resource"} <= top
    assert "puma_a" not in top
    (tmp_path / "two_arms.toml").write_text("")  # a cell file next to the task
    assert await labels(TASK.replace("use cell sandia", "use cell <>"), 12) == {
        "sandia",
        "sandia_par4",
        '"two_arms.toml"',
    }


async def test_outline_rename_and_formatting(client, tmp_path):
    uri = await _open(client, tmp_path / "job.task", TASK)
    doc = lsp.TextDocumentIdentifier(uri=uri)
    outline = await client.text_document_document_symbol_async(lsp.DocumentSymbolParams(doc))
    assert [s.name for s in outline] == ["bin", "beam", "over", "reach", "grip_it", "done_ok", "failed"]
    assert [g.name for g in outline[1].children] == ["left", "right"]
    edit = await client.text_document_rename_async(lsp.RenameParams(doc, _pos(TASK, "grip_it"), "take"))
    ranges = sorted((e.range.start.line, e.range.start.character) for e in edit.changes[uri])
    assert ranges == sorted(
        (_pos(TASK, "grip_it", n).line, _pos(TASK, "grip_it", n).character) for n in (0, 1)
    )
    assert all(e.new_text == "take" for e in edit.changes[uri])
    (whole,) = await client.text_document_formatting_async(
        lsp.DocumentFormattingParams(doc, lsp.FormattingOptions(tab_size=4, insert_spaces=True))
    )
    assert "state grip_it {\n    puma_a grip beam.left\n    puma_b grip beam.right\n" in whole.new_text
    assert "final success state done_ok { all hold }\n" in whole.new_text


async def test_the_paper_demo_opens_clean_and_a_state_elsewhere_is_checked_again_quickly(client):
    text = (EXAMPLES / "paper_demo.task").read_text()
    uri = await _open(client, EXAMPLES / "paper_demo.task", text)
    assert list(client.diagnostics[uri]) == []
    broken = text.replace("carry beam to up_ab in 2.5 s", "carry beam to up_ab in 2.5 kg", 1)
    await _change(client, uri, broken, 2)
    (d,) = client.diagnostics[uri]
    assert d.message == "'kg' is not a duration; use s, ms, min"
    assert d.range == _range(broken, "2.5 kg")
    await _change(client, uri, text, 3)
    assert list(client.diagnostics[uri]) == []
