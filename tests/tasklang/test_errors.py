"""A corpus of malformed files: each gives one located, worded error, never a traceback."""

import pytest
from task_sources import BASE, PARALLEL, mutate

import tasklang
from tasks.cli import main

CASES = {  # name: (source, line, column, message)
    "empty file": ("", 1, 1, "the file has no states: a task needs 'initial state NAME { ... }'"),
    "only a comment": ("# nothing here\n", 1, 1, "the file has no states"),
    "binary junk": ("\x00\x01\x02garbage", 1, 1, "the file contains binary data (a NUL byte)"),
    "misspelt keyword": (
        mutate("initial state reach", "initial stat reach"),
        11,
        9,
        "unexpected name 'stat'; expected 'final', 'parallel', 'state'",
    ),
    "missing arrow": (
        mutate("when all done -> close", "when all done close"),
        14,
        19,
        "a transition needs '->' before its target state, found 'close'",
    ),
    "fat arrow": (
        mutate("when all done -> close", "when all done => close"),
        14,
        19,
        "a transition needs '->' before its target state",
    ),
    "missing brace": (BASE.rstrip().rstrip("}"), 30, 34, "the file ends inside a block: a '}' is missing"),
    "semicolon": (mutate("mass 20 kg", "mass 20 kg;"), 5, 15, "unexpected character ';'"),
    "missing duration": (
        mutate("puma_a move to beam.left in 2 s", "puma_a move to beam.left in s"),
        12,
        33,
        "expected a number, found 's'",
    ),
    "a word for a number": (mutate("after 10 s", "after ten s"), 15, 11, "expected a number, found 'ten'"),
    "short vector": (mutate("at (1.3, 0.19, 0.85)", "at (1.3, 0.19)"), 6, 18, "unexpected ')'; expected ','"),
    "unknown cell": (
        mutate("use cell sandia", "use cell sandai"),
        2,
        10,
        "unknown cell 'sandai'; did you mean 'sandia'?",
    ),
    "unknown robot": (
        mutate("puma_a move to beam.left in 2 s", "puma_c move to beam.left in 2 s"),
        12,
        5,
        "unknown robot 'puma_c' in cell sandia; did you mean 'puma_b'?",
    ),
    "unknown object": (
        mutate("puma_a grip beam.left", "puma_a grip bean.left"),
        18,
        5,
        "unknown object 'bean'; did you mean 'beam'?",
    ),
    "unknown grip": (
        mutate("puma_a grip beam.left", "puma_a grip beam.lefty"),
        18,
        5,
        "object 'beam' has no grip 'lefty'; did you mean 'left'?",
    ),
    "unknown pose": (
        mutate("carry beam to raised in 3 s", "carry beam to raise in 3 s"),
        25,
        19,
        "unknown pose 'raise'; did you mean 'raised'?",
    ),
    "unknown state": (
        mutate("when all done -> close", "when all done -> closed"),
        14,
        22,
        "unknown state 'closed'; did you mean 'close'?",
    ),
    "duration in kg": (
        mutate("puma_a move to beam.left in 2 s", "puma_a move to beam.left in 2 kg"),
        12,
        33,
        "'kg' is not a duration; use s, ms, min",
    ),
    "duration without unit": (
        mutate("puma_a move to beam.left in 2 s", "puma_a move to beam.left in 2"),
        12,
        33,
        "a duration needs a unit (s, ms, min)",
    ),
    "mass in metres": (mutate("mass 20 kg", "mass 20 m"), 5, 10, "'m' is not a mass; use kg, g"),
    "force in kg": (mutate("> 80 N", "> 80 kg"), 27, 33, "'kg' is not a force; use N, kN"),
    "zero duration": (mutate("after 10 s", "after 0 s"), 15, 11, "a duration must be greater than zero"),
    "negative mass": (mutate("mass 20 kg", "mass -20 kg"), 5, 10, "a mass must be greater than zero"),
    "huge number": (mutate("after 10 s", "after 1e300 s"), 15, 11, "1e+300 is out of range for a duration"),
    "robot with two behaviours": (
        mutate("puma_b move to beam.right in 2 s", "puma_a hold"),
        13,
        5,
        "puma_a already has a behaviour in state 'reach' (line 12)",
    ),
    "no initial state": (
        mutate("initial state reach", "state reach"),
        11,
        1,
        "no initial state: mark where the task starts, e.g. 'initial state reach'",
    ),
    "two initial states": (
        mutate("state close {", "initial state close {"),
        17,
        1,
        "a second initial state 'close' (the first is 'reach')",
    ),
    "unreachable state": (
        BASE + "state orphan { after 1 s -> finished }\n",
        31,
        1,
        "state 'orphan' cannot be reached from the initial state 'reach'",
    ),
    "no way out": (
        mutate("when all done -> close", "when all done -> stuck").replace(
            "state close {", "state stuck { puma_a hold }\nstate close {"
        ),
        17,
        1,
        "state 'stuck' has no way out: add 'when ... -> STATE' or 'after T s -> STATE'",
    ),
    "final state with a transition": (
        mutate(
            "final success state finished { all hold }", "final success state finished { after 1 s -> lift }"
        ),
        29,
        32,
        "final state 'finished' cannot have transitions: the task ends there",
    ),
    "coordinating robots that hold nothing": (
        mutate("when all done -> close", "when all done -> lift").replace(
            "after 10 s -> failed", "after 10 s -> close"
        ),
        24,
        5,
        "puma_a does not hold 'beam' on entering state 'lift': grip it in every state that leads here",
    ),
    "carry without coordinate": (
        mutate("    coordinate puma_a, puma_b holding beam\n", ""),
        24,
        5,
        "carry beam needs 'coordinate ROBOT, ROBOT holding beam' in the same state",
    ),
    "grasped in a state that grips nothing": (
        mutate("when all done -> close", "when all grasped -> close"),
        14,
        10,
        "state 'reach' grips nothing: 'grasped' can never happen here",
    ),
    "done of a robot that does not move": (
        mutate("when all grasped -> lift", "when puma_a done -> lift"),
        20,
        10,
        "puma_a does not move in state 'close': 'puma_a done' can never happen",
    ),
    "object carried out of reach": (
        mutate("pose raised = (1.3, 0.45, 1.15)", "pose raised = (1.3, 0.45, 3.15)"),
        24,
        5,
        "puma_a cannot reach its grip beam.left with beam at raised at (0.877, 0.296, 3.200) m: "
        "the point is 762.4 mm beyond its reach",
    ),
    "move out of reach": (
        mutate("puma_a move to beam.left in 2 s", "puma_a move to (3.5, 0, 1) in 2 s"),
        12,
        5,
        "puma_a cannot reach '(3.5, 0, 1)' at (3.500, 0.000, 1.000) m: the point is 1987.7 mm beyond its reach",
    ),
    "move to a point reached only facing another way": (
        mutate("puma_a move to beam.left in 2 s", "puma_a move to (1.45, 0, 0.7) in 2 s"),
        12,
        5,
        "puma_a cannot reach '(1.45, 0, 0.7)' at (1.450, 0.000, 0.700) m: it reaches the point, but not "
        "facing that way: the nearest it gets is 184.3 mm from it, turned 2.6°",
    ),
    "duplicate state": (
        BASE + "state lift { after 1 s -> finished }\n",
        31,
        1,
        "state 'lift' is declared twice",
    ),
    "duplicate object": (
        mutate(
            "pose raised",
            "object beam { box 1 x 1 x 1 m mass 1 kg at (0,0,0) grip g at (0,0,0) }\npose raised",
        ),
        10,
        1,
        "object 'beam' is declared twice",
    ),
    "object without mass": (mutate("    mass 20 kg\n", ""), 3, 1, "object 'beam' needs mass"),
    "object without grips": (
        mutate(
            "    grip left at (-0.45, 0, 0.05) facing down\n    grip right at (0.45, 0, 0.05) facing down\n",
            "",
        ),
        3,
        1,
        "object 'beam' has no grip points: add 'grip NAME at (x, y, z)'",
    ),
    "facing on a carried object": (
        mutate("pose raised = (1.3, 0.45, 1.15) yaw 20 deg", "pose raised = (1.3, 0.45, 1.15) facing down"),
        10,
        15,
        "'facing' is for tools; a carried object's pose takes a position and a yaw",
    ),
    "sensor on a robot": (
        mutate("internal_force(beam)", "internal_force(puma_a)"),
        27,
        10,
        "internal_force needs an object, not 'puma_a'; valid choices: beam",
    ),
    "release of nothing": (
        mutate("puma_a move to beam.left in 2 s", "puma_a release"),
        12,
        5,
        "puma_a holds nothing to release in state 'reach'",
    ),
    "all move": (
        mutate("puma_a move to beam.left in 2 s", "all move to raised in 2 s"),
        12,
        5,
        "'all move' is not a behaviour: move each robot, or coordinate them on an object",
    ),
    "unicode in a name": (
        mutate("state close {", "state clöse {"),
        17,
        9,
        "unexpected character 'ö'; expected '{'",
    ),
    "unit given twice": (
        mutate("at (1.3, 0.19, 0.85)", "at (1.3 m, 0.19, 0.85) m"),
        6,
        9,
        "give the unit once, after the ')', or on each number, not both",
    ),
    "wrong facing": (
        mutate("facing down\n    grip right", "facing sideways\n    grip right"),
        7,
        42,
        "unexpected name 'sideways'; expected 'down' or 'up'",
    ),
    "stray number": (mutate("puma_a grip beam.left", "puma_a grip beam.left 3"), 18, 27, "unexpected '3'"),
    "a robot in two regions": (
        mutate("puma_b move to over_b", "puma_a move to over_b", PARALLEL),
        10,
        5,
        "puma_a is used by regions 'a' and 'b' of 'fetch': a robot follows one region at a time",
    ),
    "an undeclared resource": (
        mutate("uses bin  puma_a", "uses bins  puma_a", PARALLEL),
        7,
        9,
        "state 'a_pick' uses 'bins', which is not declared; did you mean 'bin'?",
    ),
    "finished outside a parallel state": (
        mutate("when all done -> close", "when all finished -> close"),
        14,
        10,
        "'finished' is about the regions of a parallel state; 'reach' has none",
    ),
    "an unknown region": (
        mutate("when all finished -> finished", "when c finished -> finished", PARALLEL),
        14,
        10,
        "unknown region 'c'; valid choices: a, b",
    ),
    "a region state leaving its region": (
        mutate("when done -> a_done", "when done -> finished", PARALLEL),
        7,
        85,
        "unknown state 'finished'; valid choices: a_done, a_pick",
    ),
    "teleop of an unknown name": (
        mutate("carry beam to raised in 3 s", "teleop bean"),
        25,
        5,
        "teleop needs a robot or an object, not 'bean'; did you mean 'beam'?",
    ),
    "teleop and carry of one object": (
        mutate("carry beam to raised in 3 s", "carry beam to raised in 3 s  teleop beam"),
        25,
        34,
        "'beam' is both carried and teleoperated in this state: choose one",
    ),
    "teleop of an object no group holds": (
        mutate("puma_a grip beam.left", "teleop beam"),
        18,
        5,
        "teleop beam needs 'coordinate ROBOT, ROBOT holding beam' in the same state",
    ),
    "a missing operator input file": (
        mutate("use cell sandia", 'use cell sandia\nuse input "nope.input"'),
        3,
        11,
        "no operator input file 'nope.input'",
    ),
    "a clearance of nothing": (
        mutate("use cell sandia", "use cell sandia\nclearance 0 mm"),
        3,
        11,
        "a length must be greater than zero",
    ),
    "a confirmation without an arrow": (
        mutate("after 10 s -> failed", 'confirm "go on?" failed'),
        15,
        22,
        "a transition needs '->' before its target state, found 'failed'",
    ),
}


def test_the_corpus_is_large_enough():
    assert len(CASES) >= 40


@pytest.mark.parametrize("name", sorted(CASES))
def test_malformed_file_gives_a_located_error(name):
    source, line, column, message = CASES[name]
    with pytest.raises(tasklang.TaskError) as info:
        tasklang.check(tasklang.parse(source, "job.task"))
    first = info.value.diagnostics[0]
    assert (first.line, first.column) == (line, column), str(info.value)
    assert message in first.message
    text = str(first)
    assert text.startswith(f"job.task:{line}:{column}: error: {first.message}")
    if source.strip() and "\x00" not in source:
        assert text.splitlines()[1].strip() == source.splitlines()[line - 1].strip()
        assert text.splitlines()[2].index("^") == 4 + column - 1


def test_smart_check_exits_one_on_every_malformed_file(tmp_path, capsys):
    for i, (source, line, column, message) in enumerate(CASES.values()):
        path = tmp_path / f"bad{i}.task"
        path.write_text(source)
        assert main(["check", str(path)]) == 1
        err = capsys.readouterr().err
        assert f"{path}:{line}:{column}: error: " in err and message in err
        assert "Traceback" not in err


def test_a_file_that_cannot_be_read_is_an_error_not_a_crash(tmp_path, capsys):
    assert main(["check", str(tmp_path / "missing.task")]) == 1
    assert (
        "missing.task:1:1: error: cannot read the file: No such file or directory" in capsys.readouterr().err
    )
    latin = tmp_path / "latin.task"
    latin.write_bytes("state caf\xe9 {}".encode("latin-1"))
    assert main(["check", str(latin)]) == 1
    assert "latin.task:1:1: error: the file is not UTF-8 text" in capsys.readouterr().err


def test_check_reports_every_error_of_a_file_not_only_the_first(tmp_path, capsys):
    names = (
        mutate("puma_b move to beam.right", "puma_b move to beam.rite")
        .replace("when all done -> close", "when all done -> clsoe")
        .replace("after 10 s -> failed", "after 10 kg -> failed")
    )
    with pytest.raises(tasklang.TaskError) as info:
        tasklang.check(tasklang.parse(names, "job.task"))
    found = [(d.line, d.column, d.message) for d in info.value.diagnostics]
    assert found[:3] == [
        (13, 20, "object 'beam' has no grip 'rite'; did you mean 'right'?"),
        (14, 22, "unknown state 'clsoe'; did you mean 'close'?"),
        (15, 11, "'kg' is not a duration; use s, ms, min"),
    ]
    assert [m for _, _, m in found[3:]] == [
        "state 'close' cannot be reached from the initial state 'reach'",
        "state 'lift' cannot be reached from the initial state 'reach'",
        "state 'finished' cannot be reached from the initial state 'reach'",
    ]
    (tmp_path / "job.task").write_text(names)
    assert main(["check", str(tmp_path / "job.task")]) == 1
    err = capsys.readouterr().err
    assert err.count(": error: ") == 6 and err.rstrip().endswith("job.task: 6 errors")
    # What the robots cannot do is found all at once too: a move too fast, a pose out of reach,
    # and shares beyond two payloads.
    limits = (
        mutate("puma_a move to beam.left in 2 s", "puma_a move to beam.left in 0.1 s")
        .replace("mass 20 kg", "mass 50 kg")
        .replace("carry beam to raised in 3 s", "carry beam to (4.5, 0, 0.7) in 3 s")
    )
    with pytest.raises(tasklang.TaskError) as info:
        tasklang.check(tasklang.parse(limits, "job.task"))
    messages = [(d.line, d.message.split(":")[0]) for d in info.value.diagnostics]
    assert messages == [
        (12, "puma_a cannot move to 'beam.left' in 0.1 s"),
        (24, "puma_a cannot reach its grip beam.left with beam at a world pose at (4.050, 0.000, 0.750) m"),
        (24, "puma_b cannot reach its grip beam.right with beam at a world pose at (4.950, 0.000, 0.750) m"),
        (24, "puma_a's share of 'beam' is 25.0 kg of its 50 kg, beyond its payload of 20 kg"),
        (24, "puma_b's share of 'beam' is 25.0 kg of its 50 kg, beyond its payload of 20 kg"),
    ]
