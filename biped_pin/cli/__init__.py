"""The ``biped-pin`` command line. Library code does not print; this module does.

Exit codes: 0 success (a walk: its verdict is ``walks``), 1 a run failed on its
own terms (a typed biped-pin error, or a walk whose verdict is not ``walks``:
its log is still written), 2 bad usage or a bad value (one line on stderr naming the argument),
130 interrupted (SIGINT), 143 terminated (SIGTERM), 129 and 131 (SIGHUP, SIGQUIT); none leaves
output files.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Sequence

from biped_pin import __version__
from biped_pin.cli import info
from biped_pin.cli.common import (
    COMMITTED_UNDER_SIGNAL,
    Parser,
    Terminated,
    abort_open_stagings,
    first_signal_only,
    nonnegative_float,
    number,
    positive_float,
    positive_int,
)
from biped_pin.cli.identify import identify_verb
from biped_pin.cli.study import sweep_verb
from biped_pin.cli.walk import view_verb, walk_verb
from biped_pin.errors import BipedError

MAX_SIDE_STEP = 1.0  # [m] a side step longer than any biped's leg is no step


def side_step(text: str) -> float:
    v = number(text, -MAX_SIDE_STEP, strict=False)
    if v > MAX_SIDE_STEP:
        raise argparse.ArgumentTypeError(f"{v} m: a side step is from -{MAX_SIDE_STEP} to {MAX_SIDE_STEP} m")
    return v


def push_spec(text: str):
    """``T,DURATION,FX,FY,FZ`` [s, s, N, N, N] as a push (:func:`biped_pin.sim.push.check_push`)."""
    from biped_pin.errors import InvalidParameter
    from biped_pin.sim.push import check_push

    try:
        t, d, fx, fy, fz = (float(x) for x in text.split(","))
        if not d > 0:  # NaN too
            raise InvalidParameter(f"DURATION = {d:g} s: expected a push lasting > 0 s")
        return check_push((t, t + d, (fx, fy, fz)))
    except ValueError as exc:
        detail = str(exc) if isinstance(exc, InvalidParameter) else "expected five numbers T,DURATION,FX,FY,FZ"
        raise argparse.ArgumentTypeError(f"{text!r}: {detail}") from None


def build_parser() -> argparse.ArgumentParser:
    """The argument parser, with one sub-command per verb."""
    parser = Parser(prog="biped-pin", description="Gait studies of the seven-joint biped of the thesis.")
    parser.add_argument("--version", action="version", version=f"biped-pin {__version__}")
    sub = parser.add_subparsers(dest="verb", required=True, parser_class=Parser)

    p = sub.add_parser("walk", help="simulate a walk; write its log (and, on request, figures, a replay, a CSV)")
    how = p.add_mutually_exclusive_group()
    how.add_argument("--steps", type=positive_int, default=None,
                     help="changes of base (default 4); with --side-steps, the side steps")
    how.add_argument("--distance", type=nonnegative_float, help="walk towards a target this far ahead [m]")
    p.add_argument("--controller", choices=["ct", "pd", "pdg", "pid", "wbc"], default=None,
                   help="computed torque, PD, PD + gravity, PID (the thesis robot), or wbc: the torque-limited "
                        "whole-body QP with DCM balance feedback (floating bases, on MuJoCo's floor, at the robot's "
                        "walking pace; docs/control.md) (default: ct for the thesis robot; for talos_legs and g1 "
                        "wbc, or ct in the constrained and ideal plants)")
    p.add_argument("--k-dcm", type=nonnegative_float, default=None,
                   help="wbc's DCM feedback gain [1/s] (default 3; 0: no balance feedback)")
    p.add_argument("--dt", type=positive_float, default=1e-3, help="control period [s] (default 0.001)")
    p.add_argument("--duration", type=positive_float,
                   help="single-support duration [s] (default 2; under wbc, the floating robots' default, 0.6 for "
                        "talos_legs, 0.5 for g1)")
    p.add_argument("--ds-duration", type=nonnegative_float,
                   help="double-support duration [s] at each change of support (floating bases; default 2, under "
                        "wbc 0.2 for talos_legs, 0.1 for g1); the thesis robot's after each change of base "
                        "(default 0, the thesis's instantaneous change)")
    p.add_argument("--first-ds", type=positive_float,
                   help="the first double support [s] (the weight onto the first stance foot; default --ds-duration, "
                        "0.5 under wbc)")
    p.add_argument("--last-ds", type=positive_float,
                   help="the last double support [s] (the weight back onto both feet; default --ds-duration, under "
                        "wbc 0.5, G1's 0.6)")
    length = p.add_mutually_exclusive_group()
    length.add_argument("--step-length", type=positive_float,
                        help="footprint spacing: how far each step moves the robot [m] (default 0.15 for the thesis "
                             "robot, 0.1 for the others; under wbc 0.25 for talos_legs, 0.2 for g1)")
    length.add_argument("--stride", type=positive_float,
                        help="swing-foot travel per step, twice the step length [m] (default 0.3 for the thesis "
                             "robot, 0.2 for the others; under wbc 0.5 for talos_legs, 0.4 for g1)")
    p.add_argument("--apex", type=positive_float, help="swing-foot apex [m] (default 0.04)")
    p.add_argument("--lateral-shift", type=positive_float,
                   help="torso-point lateral travel [m] (default 0.04)")
    p.add_argument("--out", default="out", help="output folder (default: out); the log walk.npz is always written")
    p.add_argument("--figures", action="store_true", help="also write the walk's four figures (PNG)")
    p.add_argument("--replay", action="store_true", help="also write replay.html, the browser replay")
    p.add_argument("--csv", action="store_true", help="also write walk.csv, the log as a table")
    p.add_argument("--all", action="store_true", help="write every output: the log, the CSV, the figures, the replay")
    p.add_argument("--robot", default="thesis", help="robot to walk (default thesis; see 'biped-pin robots')")
    p.add_argument("--max-steps", type=positive_int, default=200, help="the most steps accepted (default 200)")
    p.add_argument("--plant", default=None,
                   choices=["welded", "constrained", "ideal", "contact-planar", "contact-3d"],
                   help="the simulated robot: welded (the thesis robot's default), constrained (soles held; floating "
                        "bases under ct), ideal, contact-planar (thesis robot), contact-3d (MuJoCo's floor, every "
                        "robot; floating bases' default)")
    p.add_argument("--friction", type=positive_float, default=1.0, help="floor friction coefficient (default 1)")
    p.add_argument("--push", type=push_spec, metavar="T,DURATION,FX,FY,FZ",
                   help="a world force [N] on the base (the thesis robot's torso) for DURATION s from T s of the "
                        "walk; contact plants")
    feet = p.add_mutually_exclusive_group()
    feet.add_argument("--side-steps", type=side_step, metavar="M",
                      help="--steps side steps of M metres (negative: to the right), each moving both feet (2 x --steps "
                           "footsteps, 2 x --steps - 1 changes of support); floating bases, LIPM planners")
    feet.add_argument("--to", metavar="X,Y,YAW",
                      help="walk to this pose of the feet's midpoint [m, m, rad], in the world frame of the standing "
                           "robot (its origin at the right sole)")
    p.add_argument("--planner", choices=["thesis", "preview", "mpc"], default=None,
                   help="CoM planner: the thesis's pendulum (default under ct, pd, pdg, pid), ZMP preview control "
                        "(floating bases) or the ZMP-constrained LIPM QP (floating bases in both axes, the thesis "
                        "robot sagittally; the default under wbc)")
    p.add_argument("--judge", choices=["3d", "sagittal"], default="3d",
                   help="tipping judged in the sole's polygon (3d, default) or at heel and toe only (the thesis's "
                        "planar criterion)")
    p.set_defaults(func=walk_verb)

    p = sub.add_parser("view", help="live browser playback of a saved walk log")
    p.add_argument("log", help="a walk.npz written by 'biped-pin walk'")
    p.add_argument("--seconds", type=positive_float, help="stop after this long [s] (default: until Ctrl-C)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to serve on (default 127.0.0.1, this machine only; 0.0.0.0 exposes it to the network)")
    p.set_defaults(func=view_verb)

    p = sub.add_parser("figures", help="regenerate the thesis figures 3.5-3.7, 3.9 and 4.4-4.11 (3.8 is a block "
                       "diagram, not drawn) and the tracking table")
    p.add_argument("--out", default="out/figures", help="folder to write into (default: out/figures)")
    p.set_defaults(func=info.figures)

    p = sub.add_parser("urdf", help="write the URDF for Table 2.1 or changed parameters")
    p.add_argument("output", help="file to write")
    p.add_argument("--torso-mass", type=positive_float, help="m4 [kg]")
    p.add_argument("--shin-length", type=positive_float, help="l1 = l6 [m]")
    p.add_argument("--thigh-length", type=positive_float, help="l2 = l5 [m]")
    p.set_defaults(func=info.urdf)

    p = sub.add_parser("sweep", help="run a parameter sweep of walks on all cores or a Dask cluster")
    p.add_argument("space", help="a TOML file with a [grid] table or [[sample]] tables, and optional [fixed]")
    p.add_argument("--workers", type=positive_int, help="local worker processes (default: all cores; 1: serial)")
    p.add_argument("--scheduler", help="a Dask scheduler address, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--out", default="results.parquet", help="results table, .parquet or .csv (default results.parquet)")
    p.add_argument("--store", help="resume file (JSON lines); default: beside --out, removed when done")
    p.add_argument("--max-samples", type=positive_int, default=100_000, help="the most samples accepted (default 100000)")
    p.add_argument("--plot", metavar="METRIC", help="also plot this metric over --x and --y")
    p.add_argument("--x", help="parameter along the plot's x axis")
    p.add_argument("--y", help="parameter along the plot's y axis")
    p.set_defaults(func=sweep_verb)

    p = sub.add_parser("identify", help="estimate the thesis robot's base parameters from walk logs (Appendix A)")
    p.add_argument("logs", nargs="+", metavar="LOG", help="walk logs (.npz) of the thesis robot")
    p.add_argument("--motors", action="store_true",
                   help="also estimate the rotor inertias, viscous frictions, Ra and Kb")
    p.add_argument("--accel", choices=["differentiated", "logged"], default="differentiated",
                   help="rates: Savitzky-Golay of q (default, as a real robot's log) or the plant's own")
    p.add_argument("--noise", help="ANGLE_RAD,VOLTAGE_V: Gaussian noise added to q and V first (e.g. 1e-4,0.05)")
    p.add_argument("--seed", type=int, default=0, help="the noise's seed (default 0)")
    p.add_argument("--physical", action="store_true",
                   help="also fit a physically consistent robot and say how far it lies from the estimate")
    p.add_argument("--segments", type=int, default=16,
                   help="the jackknife's segments for the error bars (default 16; 1: no error bars)")
    p.add_argument("--out", default="out/identification", help="output folder (default out/identification)")
    p.set_defaults(func=identify_verb)

    p = sub.add_parser("robots", help="list the bipeds that can be loaded; --compare for the comparison table")
    p.add_argument("--compare", action="store_true", help="also print the comparison with the thesis robot")
    p.set_defaults(func=info.robots)

    p = sub.add_parser("errata", help="print the table of printed vs verified thesis items")
    p.set_defaults(func=info.errata)

    p = sub.add_parser("summary", help="load the robot and print masses, q0 and its CoG")
    p.add_argument("--urdf", help="a URDF file instead of the built-in robot")
    p.set_defaults(func=info.summary)
    return parser


NEGATIVE_VALUED = ("--push", "--noise", "--side-steps", "--to")
"""Options whose comma-separated value may start with a minus sign (argparse would read
"-1,0.1,..." as an option of its own)."""


def negative_values(argv: list[str]) -> list[str]:
    """``--push -1,...`` as ``--push=-1,...``, so that the option's own check judges it."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in NEGATIVE_VALUED and i + 1 < len(argv) and re.match(r"-[0-9.]", argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def stopped_outputs() -> str:
    """What a stopped run left: nothing partial, or, when the signal came as its outputs
    were being moved into place (held until they were), those outputs, whole.
    """
    if COMMITTED_UNDER_SIGNAL:
        return f"the signal came as its outputs were moved into place: they are whole in {COMMITTED_UNDER_SIGNAL[-1]}"
    return "no partial output was left"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code. The first SIGINT or SIGTERM
    interrupts the verb (any after it is ignored while it cleans up), and whatever
    it had staged is removed, wherever the signal came.
    """
    COMMITTED_UNDER_SIGNAL.clear()  # this run's, not an earlier call's in the same process
    with first_signal_only():
        try:
            args = build_parser().parse_args(negative_values(sys.argv[1:] if argv is None else list(argv)))
            return int(args.func(args))
        except BipedError as exc:
            print(f"biped-pin: error: {exc}", file=sys.stderr)
            return 1
        except BrokenPipeError:  # the reader of the output went away (`biped-pin errata | head`): stop quietly
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # nor fail again at the final flush
            return 141  # 128 + SIGPIPE, as the shell reports a command a closed pipe stopped
        except OSError as exc:  # a file system refusal found only while writing
            where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
            print(f"biped-pin: error: {exc.strerror or exc}{where}", file=sys.stderr)
            return 1
        except Terminated as exc:
            abort_open_stagings()
            print(f"biped-pin: terminated; {stopped_outputs()}", file=sys.stderr)
            return 128 + exc.signum
        except KeyboardInterrupt:
            abort_open_stagings()
            print(f"biped-pin: interrupted; {stopped_outputs()}", file=sys.stderr)
            return 130
        finally:
            abort_open_stagings()  # idempotent: nothing is open after a verb that ended normally
