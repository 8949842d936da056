"""`smart demo`: the simulated Sandia cell lifts and turns a beam with two or three robots."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from smart.errors import SimError

if TYPE_CHECKING:  # the simulator is imported when the demo runs, not by every command
    from smart.sim.lift import LiftPlan, LiftReport

GRASPS = ("left", "right", "middle")


def _plan(args: argparse.Namespace) -> LiftPlan:
    from smart.sim.lift import LiftPlan

    robots = tuple(r.strip() for r in args.robots.split(",") if r.strip())
    if len(robots) not in (2, 3) or len(set(robots)) != len(robots):
        raise SimError(f"--robots needs two or three different robots, got '{args.robots}'")
    return LiftPlan(
        robots,
        GRASPS[: len(robots)],
        offset_m=(0.0, args.sideways_m, args.lift_m),
        turn_deg=args.turn_deg,
        duration_s=args.seconds,
        mass_kg=args.mass_kg,
    )


def summary(plan: LiftPlan, r: LiftReport) -> tuple[str, bool]:
    W = r.weight_N
    ok = not r.slipped and r.rms_internal_N <= 0.05 * W and r.peak_internal_N <= 0.15 * W
    lines = [
        f"beam tracking error:   max {r.tracking_mm.max():6.2f} mm, final {r.tracking_mm[-1]:.2f} mm",
        f"grasp stretch:         max {r.grasp_error_mm.max():6.3f} mm",
        f"internal force:        RMS {r.rms_internal_N:6.2f} N ({100 * r.rms_internal_N / W:.1f}% of the "
        f"weight), peak {r.peak_internal_N:.2f} N ({100 * r.peak_internal_N / W:.1f}%)",
        f"wall time per tick:    network {1e6 * r.network_s / r.ticks:.0f} µs, physics "
        f"{1e6 * r.physics_s / r.ticks:.0f} µs, total {1e6 * r.wall_s / r.ticks:.0f} µs "
        f"(real-time factor {r.ticks * 1e-3 / r.wall_s:.2f})",
        "result: "
        + ("success" if ok else "FAILED: " + ("a grasp slipped" if r.slipped else "too much squeeze")),
    ]
    return "\n".join(lines), ok


def run(args: argparse.Namespace) -> int:
    plan = _plan(args)
    from smart.sim.lift import Lift
    from smart.sim.world import Mode

    mode = Mode.GUI if args.gui else Mode.DIRECT
    with Lift(plan, mode=mode) as lift:
        names = " + ".join(plan.robots)
        print(
            f"smart demo: {names} lift a {plan.mass_kg:g} kg beam {args.lift_m:g} m, move it "
            f"{args.sideways_m:g} m and turn it {plan.turn_deg:g}° in {plan.duration_s:g} s "
            f"({len(plan.robots) - 1} DUAL-KIN)"
        )
        lift.build()
        print("network (update order): " + " → ".join(lift.network.order))
        progress = _progress if sys.stderr.isatty() else None
        report = lift.run(progress=progress)
    for ev in sorted(report.events, key=lambda e: e.t_s):
        print(f"  event {ev}")
    text, ok = summary(plan, report)
    print(text)
    return 0 if ok else 1


def _progress(t_s: float, total_s: float) -> None:
    end = "\n" if t_s >= total_s else ""
    print(f"\r  simulated {t_s:5.2f} / {total_s:.2f} s", end=end, file=sys.stderr, flush=True)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "demo",
        help="lift a beam in the simulated Sandia cell with 2 or 3 robots through DUAL-KIN",
        description="Robots grasp a beam on the table of the simulated Sandia cell (pybullet, headless "
        "unless --gui) and carry it together through the SMART network. Prints tracking, grasp "
        "stretch, internal force and speed. Exit 0 when no grasp slipped and the internal force "
        "stayed within 5%% (RMS) and 15%% (peak) of the beam's weight.",
    )
    p.add_argument(
        "--robots",
        default="puma_a,puma_b",
        help="comma-separated robots, in grasp order left,right[,middle] (default: puma_a,puma_b; "
        "try puma_a,puma_b,par_a)",
    )
    p.add_argument("--seconds", type=float, default=3.0, help="duration of the motion (s)")
    p.add_argument("--lift-m", type=float, default=0.30, help="upward move (m)")
    p.add_argument("--sideways-m", type=float, default=0.26, help="sideways move (m)")
    p.add_argument("--turn-deg", type=float, default=20.0, help="turn about the vertical (deg)")
    p.add_argument("--mass-kg", type=float, default=20.0, help="mass of the beam (kg)")
    p.add_argument("--gui", action="store_true", help="open the pybullet window (needs a display)")
    p.set_defaults(func=run)
