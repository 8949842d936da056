"""Names and where they are defined: what definition, references, rename and outline use."""

from tasklang.parser import full_tree
from tasklang.symbols import SymbolKind, index

TASK = """\
use cell sandia
include "parts.task"
initial parallel state fetch {
    region a {
        initial state pick { puma_a hold  after 1 s -> done }
        final state done { puma_a hold }
    }
    region b {
        initial state pick { puma_b hold  after 2 s -> done }
        final state done { puma_b hold }
    }
    when a finished and b finished -> done
}
final success state done { all hold }
"""


def _at(ix, line: int, column: int):
    o = ix.at(line, column)
    assert o is not None, (line, column)
    return o


def test_a_regions_states_are_its_own_and_its_transitions_name_them_first():
    ix = index(full_tree(TASK)[0])
    in_a = _at(ix, 5, 56)  # "-> done" in region a
    assert ix.definition(in_a).span.line == 6
    in_b = _at(ix, 9, 56)
    assert ix.definition(in_b).span.line == 10
    top = _at(ix, 12, 39)  # the parallel state's own transition: the top-level 'done'
    assert ix.definition(top).span.line == 14
    assert [r.span.line for r in ix.references(top)] == [12, 14]


def test_finished_names_the_regions_of_its_parallel_state_and_include_names_its_file():
    ix = index(full_tree(TASK)[0])
    a = _at(ix, 12, 10)
    assert (a.kind, a.key) == (SymbolKind.REGION, "fetch/a")
    assert ix.definition(a).span.line == 4
    inc = _at(ix, 2, 12)
    assert (inc.kind, inc.key) == (SymbolKind.INCLUDE, "parts.task")


def test_the_outline_nests_regions_and_their_states_in_the_parallel_state():
    ix = index(full_tree(TASK)[0])
    (fetch, done) = ix.outline
    assert (fetch.name, [r.name for r in fetch.children]) == ("fetch", ["a", "b"])
    assert [s.name for s in fetch.children[0].children] == ["pick", "done"]
    assert fetch.span.line == 3 and fetch.span.end_line == 13 and done.name == "done"
