"""The ``biped-pin`` command line. Library code does not print; this module does."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from biped_pin import __version__
from biped_pin.errors import BipedError


def _summary(args: argparse.Namespace) -> int:
    from biped_pin.kinematics import cog_position, com_position, swing_foot_position
    from biped_pin.model import INITIAL_STATE_AS_PRINTED, load_robot

    robot = load_robot(args.urdf) if args.urdf else load_robot()
    m = robot.model
    print(f"biped-pin {__version__}: the seven-joint biped of the thesis (Table 2.1)")
    print(f"{'link':<14}{'mass [kg]':>10}")
    print(f"{'stance_foot':<14}{m.inertias[0].mass:>10.3f}")
    for j in range(1, m.njoints):
        print(f"{m.names[j]:<14}{m.inertias[j].mass:>10.3f}   (body moved by {m.names[j]})")
    print(f"total mass {sum(i.mass for i in m.inertias):.3f} kg")
    np.set_printoptions(precision=4, suppress=True)
    print(f"q0 (4.15), consistent reading (q4 printed last) [rad]: {robot.q0}")
    print(f"   as printed: {INITIAL_STATE_AS_PRINTED}")
    print(f"torso point (thesis 'CoG') at q0 [m]: {cog_position(robot, robot.q0)}")
    print(f"whole-body centre of mass at q0 [m]:  {com_position(robot, robot.q0)}")
    print(f"swing sole at q0 [m]:                 {swing_foot_position(robot, robot.q0)}")
    return 0


def _urdf(args: argparse.Namespace) -> int:
    from biped_pin.urdf import write_urdf

    path = write_urdf(args.output)
    print(f"wrote {path}")
    return 0


def _errata(args: argparse.Namespace) -> int:
    from biped_pin.thesis import ERRATA

    print(f"{'item':<9}{'kind':<10}printed -> corrected")
    for e in ERRATA:
        print(f"{e.item:<9}{e.kind:<10}{e.printed} -> {e.corrected}")
    return 0


def _figures(args: argparse.Namespace) -> int:
    from biped_pin.control import thesis_controllers
    from biped_pin.figures import chapter_4_figures
    from biped_pin.model import load_robot
    from biped_pin.simulate import simulate_step, thesis_step
    from planners import SpringFootPendulum, observer_gains, plan_cog_x, state_feedback_gains
    from planners.figures import chapter_3_figures

    robot = load_robot()
    refs, jt = thesis_step(robot)
    pend = SpringFootPendulum()
    plan = plan_cog_x(pend, state_feedback_gains(pend), observer_gains(pend))
    written = chapter_3_figures(plan, refs, args.out)
    logs = {}
    for name, law in thesis_controllers(robot).items():
        print(f"simulating the thesis step with {law.name} ...", flush=True)
        logs[name] = simulate_step(robot, jt, law)
    written += chapter_4_figures(logs, args.out, robot.params)
    for path in written:
        print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser, with one sub-command per verb."""
    parser = argparse.ArgumentParser(prog="biped-pin", description=__doc__)
    parser.add_argument("--version", action="version", version=f"biped-pin {__version__}")
    sub = parser.add_subparsers(dest="verb", required=True)
    p = sub.add_parser("summary", help="load the robot and print masses, q0 and its CoG")
    p.add_argument("--urdf", help="a URDF file instead of the built-in robot")
    p.set_defaults(func=_summary)
    p = sub.add_parser("urdf", help="write the URDF of Table 2.1")
    p.add_argument("output", help="file to write")
    p.set_defaults(func=_urdf)
    p = sub.add_parser("figures", help="regenerate the thesis figures of chapters 3 and 4")
    p.add_argument("--out", default="out/figures", help="folder to write into (default: out/figures)")
    p.set_defaults(func=_figures)
    p = sub.add_parser("errata", help="print the thesis items found wrong")
    p.set_defaults(func=_errata)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (2 for usage, 1 for bad values)."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except BipedError as exc:
        print(f"biped-pin: error: {exc}", file=sys.stderr)
        return 1
