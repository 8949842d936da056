"""A run moved by the last bits on purpose: the start joints by ±1e-9 rad, the gravity by 1 + 1e-12,
the same way for the same robot and seed, in pybullet's cell and in an ideal robot."""

import numpy as np
import pytest

from smart.cells import sandia
from smart.perturbation import ENV, Perturbation, PerturbationError
from smart.robot import IdealRobot
from smart.sim.quiet_pybullet import pb
from smart.sim.world import World
from smart.tools.scenes import puma_model


def test_a_spec_is_read_key_by_key_and_a_bad_one_says_what_is_wanted():
    assert Perturbation.parse("") == Perturbation()
    assert Perturbation.parse("joints=1e-9, gravity=-1e-12,seed=4") == Perturbation(1e-9, -1e-12, 4)
    assert Perturbation.parse("").exact and not Perturbation.parse("gravity=1e-12").exact
    with pytest.raises(PerturbationError, match="KEY one of joints, gravity, seed"):
        Perturbation.parse("joint=1e-9")
    with pytest.raises(PerturbationError, match="'tiny' is not a number"):
        Perturbation.parse("joints=tiny")
    with pytest.raises(PerturbationError, match="within 1e-3"):
        Perturbation.parse("joints=0.1")


def test_each_start_joint_moves_by_the_size_asked_the_same_way_for_the_same_robot_and_seed():
    p = Perturbation(joints_rad=1e-9, seed=2)
    q = np.linspace(-1.0, 1.0, 6)
    moved = p.start_joints("puma_a", q)
    assert np.abs(moved - q) == pytest.approx(np.full(6, 1e-9), rel=1e-6)
    np.testing.assert_array_equal(moved, p.start_joints("puma_a", q))
    assert not np.array_equal(moved, p.start_joints("puma_b", q)), "each robot its own signs"
    assert not np.array_equal(moved, Perturbation(joints_rad=1e-9, seed=3).start_joints("puma_a", q))
    np.testing.assert_array_equal(Perturbation().start_joints("puma_a", q), q)


def test_the_cell_starts_its_robots_moved_and_its_gravity_scaled(monkeypatch):
    p = Perturbation(joints_rad=1e-9, gravity_rel=1e-12, seed=5)
    cell = sandia().with_robots(["puma_a"])
    with World(cell, perturbation=p) as w:
        r = w.robot("puma_a")
        q = [s[0] for s in pb.getJointStates(r.body, r.joint_ids, physicsClientId=w.client)]
        np.testing.assert_array_equal(q, p.start_joints("puma_a", cell.robot("puma_a").start_q()))
        assert w.perturbation == p
    monkeypatch.setenv(ENV, "joints=1e-9,seed=5")
    with World(cell) as w:
        assert w.perturbation == Perturbation(joints_rad=1e-9, seed=5), "SMART_PERTURB's by default"


def test_an_ideal_robot_starts_moved_as_the_environment_asks(monkeypatch):
    q0 = np.full(6, 0.3)
    monkeypatch.delenv(ENV, raising=False)
    np.testing.assert_array_equal(IdealRobot("puma_a", puma_model(), q0).q, q0)
    monkeypatch.setenv(ENV, "joints=1e-9")
    moved = IdealRobot("puma_a", puma_model(), q0).q
    assert np.abs(moved - q0).max() == pytest.approx(1e-9, rel=1e-6)
