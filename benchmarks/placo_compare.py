"""Our LIPM planners side by side with PlaCo's, on the same supports, timing and CoM height.

    python benchmarks/placo_compare.py [--out docs/figures] [--walk] [--steps] [--case FILE]

PlaCo (``placo`` from PyPI) pins its own Pinocchio (3.8 today, against the product's
4.1), so it runs in an environment of its own: the first run creates ``.venv-placo``
beside the project (``python -m venv`` + ``pip install placo``) and calls PlaCo there in
a subprocess; the product's environment is never touched. What is compared:

- the LIPM layer: PlaCo's ``placo.LIPM`` chained over the supports with the constraints
  of its walk pattern generator (the ZMP in each support polygon with a margin, hard; the
  ZMP reference, soft; at rest over the final support), against our QP
  (:func:`biped_pin.planners.lipm_mpc.plan_lipm`) and Kajita's preview control: CoM and
  ZMP differences, ZMP margins, peak CoM acceleration, and the time per second of plan;
- with ``--walk``, the whole-body walk of Talos legs from each plan through the same IK
  and the same plant (PlaCo's HumanoidRobot needs its own URDF conventions, so its CoM
  plan goes through our numerical IK rather than its kinematics solver).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
VENV = ROOT / ".venv-placo"

PLACO_SCRIPT = r"""
import json, sys, time
import numpy as np
import placo

spec = json.load(sys.stdin)
omega2 = spec["g"] / spec["height"]
dt, margin = spec["dt"], spec["margin"]
t0 = time.perf_counter()
problem = placo.Problem()
lipms = []
for i, s in enumerate(spec["supports"]):
    n = max(1, int(round((s["end"] - s["start"]) / dt)))
    if not lipms:
        x0 = np.array(spec["start"])
        lipms.append(placo.LIPM(problem, dt, n, s["start"], x0, np.zeros(2), np.zeros(2)))
    else:
        lipms.append(placo.LIPM.build_LIPM_from_previous(problem, dt, n, s["start"], lipms[-1]))
    lipm, poly = lipms[-1], np.array(s["polygon"])
    for k in range(1, n + 1):
        tk = s["start"] + k * dt
        problem.add_constraint(placo.PolygonConstraint.in_polygon_xy(lipm.zmp(k, omega2), poly, margin))
        ref = np.array(s["ref"][k - 1])
        problem.add_constraint(lipm.zmp(k, omega2) == ref).configure("soft", 1.0)
last, end = lipms[-1], np.array(spec["end"])
problem.add_constraint(last.pos(last.timesteps) == end)
problem.add_constraint(last.vel(last.timesteps) == np.zeros(2))
problem.add_constraint(last.acc(last.timesteps) == np.zeros(2))
problem.solve()
trajs = [l.get_trajectory() for l in lipms]
seconds = time.perf_counter() - t0  # from building the problem to its trajectories; the sampling below is not timed
starts = [s["start"] for s in spec["supports"]]
out = {"com": [], "vel": [], "acc": [], "zmp": []}
for t in spec["samples"]:
    i = max(0, min(len(trajs) - 1, int(np.searchsorted(starts, t, side="right")) - 1))
    tr = trajs[i]
    out["com"].append(list(tr.pos(t)))
    out["vel"].append(list(tr.vel(t)))
    out["acc"].append(list(tr.acc(t)))
    out["zmp"].append(list(tr.zmp(t, omega2)))
out["seconds"] = seconds
json.dump(out, sys.stdout)
"""


def placo_python() -> Path:
    """The interpreter of PlaCo's own environment, created on first use."""
    py = VENV / "bin" / "python"
    if not py.exists():
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "--quiet", "placo", "numpy"], check=True)
    return py


def talos_supports(n_steps: int = 4, length: float = 0.2, ss: float = 1.0, ds: float = 0.4, robot: str = "talos_legs",
                   first_ds: float = 2.0):
    """A robot's standing feet (Talos legs' by default), a straight walk of ``n_steps`` of
    ``length`` [m] at ``ss`` / ``ds`` [s] single and double supports after ``first_ds`` [s]
    standing, and its supports; the LIPM height [m]."""
    import pinocchio as pin

    from biped_pin import load_robot
    from biped_pin.planners.footsteps import Footstep, straight, timeline
    from biped_pin.robot.pendulum import com_height

    b = load_robot(robot)
    d = b.model.createData()
    pin.framesForwardKinematics(b.model, d, b.q0)
    feet = {leg: d.oMf[b.model.getFrameId(b.sole_frame(leg))].translation for leg in ("right", "left")}
    right, left = Footstep("right", *feet["right"][:2]), Footstep("left", *feet["left"][:2])
    sup = timeline(right, left, straight(right, left, n_steps, length), ss, ds, b.support_polygon("right"),
                   b.support_polygon("left"), first_ds=first_ds)
    return b, sup, com_height(b) - 0.05


def run_placo(supports, height: float, dt: float, margin: float, samples, g: float = 9.81) -> dict:
    from biped_pin.planners.footsteps import zmp_reference

    spec = {"g": g, "height": height, "dt": dt, "margin": margin, "samples": list(map(float, samples)),
            "start": list(map(float, supports[0].zmp_from)), "end": list(map(float, supports[-1].zmp_to)),
            "supports": []}
    for s in supports:
        n = max(1, int(round((s.end - s.start) / dt)))
        tk = s.start + dt * np.arange(1, n + 1)
        # PlaCo takes its polygons clockwise (its own tests), ours are counter-clockwise.
        spec["supports"].append({"start": s.start, "end": s.end, "polygon": s.polygon[::-1].tolist(),
                                 "ref": zmp_reference(supports, tk).tolist()})
    r = subprocess.run([str(placo_python()), "-c", PLACO_SCRIPT], input=json.dumps(spec), capture_output=True,
                       text=True, check=True)
    out = json.loads(r.stdout)
    return {k: np.array(v) if k != "seconds" else v for k, v in out.items()}


def read_case(path: str | None, function, ap: argparse.ArgumentParser) -> dict:
    """A --case file's arguments of ``function`` ({} without one); a file that cannot be read,
    or names an argument ``function`` does not take, is the parser's one-line error."""
    import inspect

    if path is None:
        return {}
    try:
        case = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        ap.error(f"--case {path}: {exc}")
    known = set(inspect.signature(function).parameters)
    if not isinstance(case, dict) or set(case) - known:
        ap.error(f"--case {path}: expected a JSON object of some of {sorted(known)}")
    return case


def margins(zmp, time, supports):
    """The ZMP's distance inside the support polygon at each time [m]."""
    from biped_pin.robot.support import polygon_margin

    out = []
    for t, p in zip(time, zmp):
        s = next((s for s in supports if s.start <= t < s.end), supports[-1])
        out.append(float(polygon_margin(p, s.polygon)))
    return np.array(out)


def main(argv=None) -> int:
    from biped_pin.planners.lipm_mpc import ZMP_MARGIN, plan_lipm, preview_plan, resample

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out", help="where the figure goes (default out; docs/figures holds the docs' own)")
    ap.add_argument("--repeat", type=int, default=5, help="timing repetitions (medians)")
    ap.add_argument("--case", help="a JSON file of talos_supports' arguments (robot, n_steps, length, ss, ds, "
                                   "first_ds) instead of the default case")
    ap.add_argument("--steps", action="store_true",
                    help="time the QP's sparse and dense forms and PlaCo at QP steps of 50, 20, 10 and 5 ms instead")
    args = ap.parse_args(argv)
    case = read_case(args.case, talos_supports, ap)
    b, sup, h = talos_supports(**case)
    if args.case:
        print(f"case {args.case}: {case}")
    if args.steps:
        return step_table(sup, h, max(1, min(args.repeat, 3)))
    dt = 0.05
    T = sup[-1].end
    t = np.arange(0, T, 0.01)
    times = {"ours (QP)": [], "ours (preview)": [], "PlaCo": []}
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        qp = plan_lipm(sup, h, dt=dt)
        times["ours (QP)"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        pv = preview_plan(sup, h)
        times["ours (preview)"].append(time.perf_counter() - t0)
        pc = run_placo(sup, h, dt, ZMP_MARGIN, t)
        times["PlaCo"].append(pc["seconds"])
    ours, prev = resample(qp, t), resample(pv, t)
    rows = []
    for name, com, zmp, acc in (("ours (QP)", ours.com, ours.zmp, ours.acc), ("ours (preview)", prev.com, prev.zmp,
                                                                           prev.acc),
                                ("PlaCo", pc["com"], pc["zmp"], pc["acc"])):
        m = margins(zmp, t, sup)
        rows.append((name, float(np.median(times[name])) / T * 1e3, m.min() * 1e3, np.abs(acc).max(),
                     np.abs(com - pc["com"]).max() * 1e3, np.abs(zmp - pc["zmp"]).max() * 1e3))
    print(f"Talos legs, 4 steps of 0.2 m, 1.0 s single and 0.4 s double supports (2 s standing first), CoM at {h:.3f} m, "
          f"{T:.1f} s of plan, QP step {dt} s")
    print(f"{'planner':<16}{'ms per s of plan':>18}{'min ZMP margin mm':>20}{'peak |CoM acc| m/s2':>22}"
          f"{'max |dCoM| vs PlaCo mm':>24}{'max |dZMP| vs PlaCo mm':>24}")
    for r in rows:
        print(f"{r[0]:<16}{r[1]:>18.2f}{r[2]:>20.1f}{r[3]:>22.3f}{r[4]:>24.2f}{r[5]:>24.2f}")
    _figure(Path(args.out) / "planners_talos.png", t, sup, ours, prev, pc)
    return 0


def step_table(sup, h, repeat: int) -> int:
    """Seconds to plan the case at each QP step: ours sparse (PIQP), ours dense (DAQP; not
    at 5 ms, where it takes minutes), PlaCo (its own clock, from building its problem to
    its solution, as ours); medians of ``repeat``, and ratios to PlaCo in the same run."""
    from biped_pin.planners.lipm_mpc import ZMP_MARGIN, plan_lipm, resample

    T = sup[-1].end
    t = np.arange(0, T, 0.005)
    print("| QP step [ms] | ours, sparse [s] | ours, dense [s] | PlaCo [s] | sparse / PlaCo | dense / PlaCo "
          "| max CoM difference sparse - dense [m] |")
    print("|---|---|---|---|---|---|---|")
    for dt in (0.05, 0.02, 0.01, 0.005):
        sparse, dense, placo = [], [], []
        for _ in range(repeat):
            t0 = time.perf_counter()
            a = plan_lipm(sup, h, dt=dt)
            sparse.append(time.perf_counter() - t0)
            if dt >= 0.01:
                t0 = time.perf_counter()
                d = plan_lipm(sup, h, dt=dt, solver="dense")
                dense.append(time.perf_counter() - t0)
            placo.append(run_placo(sup, h, dt, ZMP_MARGIN, t)["seconds"])
        ps, pp = float(np.median(sparse)), float(np.median(placo))
        pd = float(np.median(dense)) if dense else float("nan")
        diff = np.abs(resample(a, t).com - resample(d, t).com).max() if dense else float("nan")
        print(f"| {dt * 1e3:g} | {ps:.3f} | {pd:.3f} | {pp:.3f} | {ps / pp:.3f} | {pd / pp:.3f} | {diff:.1e} |",
              flush=True)
    return 0


def _figure(path: Path, t, sup, ours, prev, pc) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    ax = axes[0]
    for s in sup:
        if s.phase != "ds":
            P = np.vstack([s.polygon, s.polygon[:1]])
            ax.plot(P[:, 0], P[:, 1], color="0.6", lw=1)
    for name, plan, style in (("ours (QP)", ours, "-"), ("ours (preview)", prev, "--")):
        ax.plot(plan.com[:, 0], plan.com[:, 1], style, label=f"CoM, {name}")
        ax.plot(plan.zmp[:, 0], plan.zmp[:, 1], style, lw=0.8, label=f"ZMP, {name}")
    ax.plot(pc["com"][:, 0], pc["com"][:, 1], ":", color="k", label="CoM, PlaCo")
    ax.plot(pc["zmp"][:, 0], pc["zmp"][:, 1], ":", color="r", lw=0.8, label="ZMP, PlaCo")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Seen from above: soles, CoM and ZMP")
    ax.legend(fontsize=7, loc="upper left")
    ax = axes[1]
    ax.plot(t, ours.zmp[:, 1], label="ZMP y, ours (QP)")
    ax.plot(t, prev.zmp[:, 1], "--", label="ZMP y, preview")
    ax.plot(t, pc["zmp"][:, 1], ":", color="r", label="ZMP y, PlaCo")
    ax.plot(t, ours.com[:, 1], label="CoM y, ours (QP)")
    ax.plot(t, pc["com"][:, 1], ":", color="k", label="CoM y, PlaCo")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path}")


if __name__ == "__main__":
    sys.exit(main())
