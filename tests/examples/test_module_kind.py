"""A module kind built from the template (`examples/module_kind`: a module and its kernel, two
files): the network finds its kernel and runs it compiled in its plan, with no edit anywhere
else, and it behaves as its equations say."""

import json

import numpy as np
import pytest
from jit_modes import ROOT, run_script

from smart.waves import task_impedance

SCRIPT = f"""
import json, sys
import numpy as np, pinocchio as pin
sys.path.insert(0, {str(ROOT / "examples")!r})
from module_kind import Damper, DamperConstants
from smart.kernels import registered
from smart.modules import Path, PathConstants
from smart.network import Network
from smart.trajectory import PoseTrajectory
from smart.waves import task_impedance

c = DamperConstants(damping_t=150.0, damping_r=4.0)
B = tuple(task_impedance(c.B_t, c.B_r))
start = pin.SE3.Identity()
goal = pin.SE3(pin.exp3(np.array([0.0, 0.0, 0.4])), np.array([0.3, -0.2, 0.1]))
path = Path("path", PathConstants(B), trajectory=PoseTrajectory(start, goal, 0.5))
damper = Damper("damper", c)
net = Network()
net.build([path, damper], [("path.out", "damper.contact")])
rows = []
for _ in range(400):
    net.step()
    v = path.out.fwd.value.v  # the twist the path imposed this tick
    rows.append([list(v), list(damper.force), list(damper.contact.a), list(damper.contact.b)])
print(json.dumps({{
    "compiled": damper.compiled,
    "kernels": [k.__name__ for k in registered()],
    "rows": rows,
    "energy": net.module_energy()["damper"],
}}))
"""


def _run(disable_jit: bool) -> dict:
    return run_script(SCRIPT, disable_jit)


def test_a_kind_made_from_the_template_runs_compiled_as_its_equations_say():
    out = _run(False)
    assert out["compiled"] and "module_kind.damper_kernel" in out["kernels"]
    c = np.array([150.0] * 3 + [4.0] * 3)
    B = task_impedance(200.0, 10.0)
    W = np.sqrt(B)
    absorbed = 0.0
    for v, force, a, b in ([np.array(x) for x in row] for row in out["rows"]):
        u = np.sqrt(2.0) * a / W / (1.0 + c / B)  # the port's velocity, from the wave that came in
        assert np.allclose(force, c * u, rtol=1e-12, atol=1e-15), "f = c·v"
        assert np.allclose(b, (B - c) / (B + c) * a, rtol=1e-12, atol=1e-15), "it reflects (B − c)/(B + c)"
        assert np.allclose(u, v, rtol=0.05, atol=2e-4), "the damped point moves as the path drives it"
        absorbed += float(force @ u) * 1e-3
    assert max(abs(np.array(row[0])).max() for row in out["rows"]) > 0.3, "the path moved it"
    assert out["energy"] == pytest.approx(absorbed, rel=1e-9) and absorbed > 0.05, "it absorbs c·v², J"


def test_the_template_kind_compiled_and_run_as_python_give_the_same_run():
    compiled, python = _run(False), _run(True)
    assert json.dumps(compiled["rows"]) == json.dumps(python["rows"])
