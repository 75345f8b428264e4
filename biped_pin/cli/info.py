"""The informational verbs: summary, urdf, errata, figures, robots."""

from __future__ import annotations

import argparse

import numpy as np

from biped_pin import __version__
from biped_pin.cli.common import Staging, output_file, output_folder, progress_bar, refuse_foreign_files, report
from biped_pin.errors import BipedError


def summary(args: argparse.Namespace) -> int:
    from biped_pin.kinematics.forward import cog_position, com_position, swing_foot_position
    from biped_pin.robot.thesis import INITIAL_STATE_AS_PRINTED
    from biped_pin.robot.thesis import load_thesis_robot as load_robot

    robot = load_robot(args.urdf) if args.urdf else load_robot()
    m = robot.model
    print(f"biped-pin {__version__}: the seven-joint biped of the thesis (Table 2.1)")
    print(f"{'body':<14}{'mass [kg]':>10}")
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


def urdf(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from biped_pin.robot.params import THESIS_PARAMS
    from biped_pin.robot.urdf import write_urdf

    p = THESIS_PARAMS
    if args.torso_mass is not None:
        p = replace(p, torso=replace(p.torso, mass=args.torso_mass))
    if args.shin_length is not None:
        p = replace(p, shin=replace(p.shin, length=args.shin_length))
    if args.thigh_length is not None:
        p = replace(p, thigh=replace(p.thigh, length=args.thigh_length))
    path = write_urdf(output_file(args.output, "OUTPUT"), p)
    print(f"wrote {path}")
    return 0


def errata(args: argparse.Namespace) -> int:
    from biped_pin.thesis import ERRATA

    print(f"{'item':<9}{'kind':<10}printed -> corrected   [test]")
    for e in ERRATA:
        print(f"{e.item:<9}{e.kind:<10}{e.printed} -> {e.corrected}   [{e.test}]")
    print("the full list, with the items outside section 2.5: docs/errata.md")
    return 0


FIGURE_OUTPUTS = frozenset({f"fig_3_{i}.png" for i in (5, 6, 7, 9)} | {f"fig_4_{i}.png" for i in range(4, 12)}
                           | {"tracking.md"})
"""What the figures verb writes."""


def figures(args: argparse.Namespace) -> int:
    out = output_folder(args.out, "--out")
    refuse_foreign_files(out, "figures", set(FIGURE_OUTPUTS), "--out")  # before any work
    from biped_pin.control import thesis_controllers
    from biped_pin.planners import SpringFootPendulum, observer_gains, plan_cog_x, state_feedback_gains
    from biped_pin.plots.chapter3 import chapter_3_figures
    from biped_pin.plots.walk import chapter_4_figures
    from biped_pin.robot.thesis import load_thesis_robot
    from biped_pin.sim.welded import simulate_step, thesis_step

    robot = load_thesis_robot()
    refs, jt = thesis_step(robot)
    pend = SpringFootPendulum()
    plan = plan_cog_x(pend, state_feedback_gains(pend), observer_gains(pend))
    stage = Staging(out, "figures")
    with stage as folder:
        chapter_3_figures(plan, refs, folder)
        laws = thesis_controllers(robot)
        bar = progress_bar(len(laws), "simulating")
        logs = {}
        for i, (name, law) in enumerate(laws.items()):
            logs[name] = simulate_step(robot, jt, law)
            bar(i + 1, len(laws))
        chapter_4_figures(logs, folder, robot.params)
    report(stage.written)
    return 0


def robots(args: argparse.Namespace) -> int:
    from biped_pin.robot.compare import compare, comparison_markdown
    from biped_pin.robot.registry import list_robots, load_robot

    print(f"{'robot':<12}{'source':<22}{'mass [kg]':>10}  walk")
    for spec in list_robots():
        try:
            mass = f"{load_robot(spec.name).mass:10.3f}"
        except BipedError as exc:
            mass = f"{'-':>10}"
            spec_note = f"cannot load: {exc}"
        else:
            spec_note = ("yes: welded stance sole, motors" if spec.name == "thesis"
                         else "yes: floating base, contact constraints, no motor model") \
                if spec.walkable else f"no: {spec.why}"
        print(f"{spec.name:<12}{spec.source:<22}{mass}  {spec_note}")
    if args.compare:
        print()
        print(comparison_markdown(compare()), end="")
    return 0



__all__ = ["errata", "figures", "robots", "summary", "urdf"]
