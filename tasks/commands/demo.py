"""`smart demo`: two or three robots of the Sandia cell lift and turn a beam together.

The demo is a task made from its options and run as `smart run` runs a file (the same
runner, the same summary, the same figures): ``--print-task`` shows it, to be saved and
changed.
"""

from __future__ import annotations

import argparse

from smart.gravity import G_MPS2
from tasks.commands.run import EXIT_HELP, add_run_options, execute

GRIPS = {"left": -0.45, "right": 0.45, "middle": 0.0}  # along the beam, from its centre (m)
PEAK_SHARE = 0.15  # of the beam's weight: the squeeze beyond which the lift is a failure

TEMPLATE = """\
# Made by `smart demo`: {names} lift a {mass:g} kg beam through DUAL-KIN.
task demo "{names} lift a {mass:g} kg beam {lift:g} m, move it {side:g} m and turn it {turn:g}°"
use cell sandia

object beam {{
    box 1.2 x 0.1 x 0.1 m
    mass {mass:g} kg
    at (1.3, 0.19, 0.85)
{grips}
}}

pose raised = (1.3, {y:g}, {z:g}) yaw {turn:g} deg

initial state approach {{
{above}
    when all done -> reach
    after 10 s -> fault
}}
state reach {{
{reach}
    when all done -> close
}}
state close {{
{close}
    when all grasped -> lift
    when fault -> fault
}}
state lift {{
    coordinate {group} holding beam
    carry beam to raised in {seconds:g} s
    when done -> finished
    when internal_force(beam) > {peak:.0f} N or slip or fault -> fault
}}
final success state finished {{ all hold }}
final failure state fault {{ all hold }}
"""


def robots_of(text: str) -> list[str]:
    """Two or three different robots of the Sandia cell, in grip order left, right, middle."""
    from smart.cells import sandia
    from smart.errors import SimError

    robots = [r.strip() for r in text.split(",") if r.strip()]
    if len(robots) not in (2, 3) or len(set(robots)) != len(robots):
        raise SimError(f"--robots needs two or three different robots, got '{text}'")
    cell = sandia()
    for r in robots:
        cell.robot(r)  # an unknown robot: the cell's choices
    return robots


def task_source(args: argparse.Namespace) -> str:
    """The demo's task, from its options."""
    robots = robots_of(args.robots)
    grips = list(GRIPS)[: len(robots)]
    pairs = list(zip(robots, grips, strict=True))
    return TEMPLATE.format(
        names=" + ".join(robots),
        mass=args.mass_kg,
        lift=args.lift_m,
        side=args.sideways_m,
        turn=args.turn_deg,
        seconds=args.seconds,
        y=round(0.19 + args.sideways_m, 6),
        z=round(0.85 + args.lift_m, 6),
        grips="\n".join(f"    grip {g} at ({GRIPS[g]:g}, 0, 0.05) facing down" for g in grips),
        above="\n".join(f"    {r} move to beam.{g} above 0.1 m in 2 s" for r, g in pairs),
        reach="\n".join(f"    {r} move to beam.{g} in 1 s" for r, g in pairs),
        close="\n".join(f"    {r} grip beam.{g}" for r, g in pairs),
        group=", ".join(robots),
        peak=PEAK_SHARE * G_MPS2 * args.mass_kg,
    )


def cmd(args: argparse.Namespace) -> int:
    import tasklang

    source = task_source(args)
    if args.print_task:
        print(source, end="")
        return 0
    try:
        program = tasklang.check(tasklang.parse(source, "demo.task"))
    except tasklang.TaskError as err:  # options the cell cannot do: too far, too fast, too heavy
        print(err, end="" if str(err).endswith("\n") else "\n")
        print(
            "smart demo: the task made from these options (--print-task shows it) is not one the cell can do"
        )
        return 1
    return execute(program, args)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "demo",
        help="two or three robots of the simulated Sandia cell lift and turn a beam through DUAL-KIN",
        description="Robots come to a beam on the table of the simulated Sandia cell (pybullet,\n"
        "headless unless --gui), grip it and carry it together through the SMART network: a task\n"
        "made from these options (--print-task shows it), run as `smart run` runs a file, with\n"
        "the same summary and figures. The lift fails if the squeeze on the beam passes 15 % of\n"
        "its weight or a grip slips.",
        epilog=EXIT_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--robots",
        default="puma_a,puma_b",
        help="comma-separated robots, in grip order left,right[,middle] (default: puma_a,puma_b; "
        "try puma_a,puma_b,par_a)",
    )
    p.add_argument("--seconds", type=float, default=3.0, help="duration of the carry (s)")
    p.add_argument("--lift-m", type=float, default=0.30, help="upward move (m)")
    p.add_argument("--sideways-m", type=float, default=0.26, help="sideways move (m)")
    p.add_argument("--turn-deg", type=float, default=20.0, help="turn about the vertical (deg)")
    p.add_argument("--mass-kg", type=float, default=20.0, help="mass of the beam (kg)")
    p.add_argument("--print-task", action="store_true", help="print the task the demo runs, and stop")
    add_run_options(p)
    p.set_defaults(func=cmd)
