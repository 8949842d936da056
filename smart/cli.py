"""The `smart` command: list modules, run the demo, measure speed."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from smart.errors import SmartError


def _cmd_modules(args: argparse.Namespace) -> int:
    from smart.catalog import describe_modules

    print(describe_modules())
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from smart.chains import coordinated
    from smart.demo_scene import beam_scene, rotz
    from smart.kinematics import pose_error
    from smart.network import Network

    n = args.robots
    scene = beam_scene(n)
    lift = np.array([0.0, args.sideways_m, args.lift_m])
    target = pin.SE3(rotz(np.radians(args.turn_deg)), scene.X_W_obj.translation + lift)
    net = Network()
    e = net.edit()
    coordinated("beam", scene.arms, scene.grasps, target_W=target, duration_s=args.seconds).add_to(e)
    e.commit()
    print(
        f"smart demo: {n} ideal PUMA 760s carry a beam {np.linalg.norm(lift):.2f} m and turn it "
        f"{args.turn_deg:g}° in {args.seconds:g} s through {n - 1} DUAL-KIN module(s)"
    )
    print("network (update order): " + " → ".join(net.order))
    rel0 = [scene.grasps[0].inverse() * g for g in scene.grasps]
    worst_rel = 0.0
    ticks = int((args.seconds + 1.0) / net.dt_s)
    events = []
    t_wall = time.perf_counter()
    for k in range(ticks):
        events += net.step()
        scene.step_robots(net.dt_s)
        X0 = scene.tool_world(0)
        for j in range(1, n):
            rel = rel0[j].inverse() * (X0.inverse() * scene.tool_world(j))
            worst_rel = max(worst_rel, float(np.linalg.norm(rel.translation)))
        if sys.stdout.isatty() and k % 100 == 0:
            print(f"\r  t = {net.t_s:5.2f} s", end="", flush=True)
    wall = time.perf_counter() - t_wall
    if sys.stdout.isatty():
        print("\r", end="")
    err = pose_error(target, scene.tool_world(0) * scene.grasps[0].inverse())
    for ev in events:
        print(f"  event {ev}")
    print(
        f"final object error:     {np.linalg.norm(err[:3]) * 1e3:8.3f} mm, "
        f"{np.degrees(np.linalg.norm(err[3:])):.4f}°"
    )
    print(f"worst relative grasp:   {worst_rel * 1e3:8.3f} mm (rigid object: should stay ~0)")
    energy = net.module_energy()
    print("energy absorbed per module (J; passive modules ≥ 0, PATH is the source):")
    for name, value in energy.items():
        print(f"  {name:16s} {value:12.6f}")
    print(f"simulated {net.t_s:.2f} s in {wall:.2f} s of wall time")
    ok = worst_rel < 1e-3 and np.linalg.norm(err[:3]) < 1e-3
    print("result: " + ("success" if ok else "FAILED: tolerance exceeded"))
    return 0 if ok else 1


def _cmd_bench(args: argparse.Namespace) -> int:
    from smart.bench import format_table, time_ticks

    results = []
    for n in (1, 2, 3):
        print(f"timing {n} robot(s) over {args.ticks} ticks...", file=sys.stderr)
        results.append(time_ticks(n, args.ticks))
    print(format_table(results))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="smart",
        description="smart-tasks: command several industrial robots from one network of passive "
        "SMART modules (wave variables, DUAL-KIN for robots that hold one object).",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("modules", help="list every module with its ports, impedances and constants")
    p.set_defaults(func=_cmd_modules)
    p = sub.add_parser(
        "demo",
        help="carry a beam with 2 or 3 ideal PUMA 760s through DUAL-KIN and report what happened",
        description="Run the coordinated network on ideal kinematic robots (no simulator) and print "
        "tracking, grasp rigidity, events and the energy each module absorbed. Exit 0 on success.",
    )
    p.add_argument("--robots", type=int, choices=(2, 3), default=2, help="robots holding the beam")
    p.add_argument("--seconds", type=float, default=3.0, help="duration of the motion (s)")
    p.add_argument("--lift-m", type=float, default=0.4, help="upward move (m)")
    p.add_argument("--sideways-m", type=float, default=0.3, help="sideways move (m)")
    p.add_argument("--turn-deg", type=float, default=30.0, help="turn about the vertical (deg)")
    p.set_defaults(func=_cmd_demo)
    p = sub.add_parser("bench", help="median time of one network tick for 1, 2 and 3 robots")
    p.add_argument("--ticks", type=int, default=3000, help="ticks timed per network")
    p.set_defaults(func=_cmd_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except SmartError as err:
        print(f"smart: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into head & co.
        return 0
    except KeyboardInterrupt:
        print("smart: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
