"""The one log of a walk, whatever the robot and the plant: :class:`WalkLog`."""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped_pin.errors import InvalidInput
from biped_pin.io import atomic_path

Array = NDArray[np.float64]

_TEXT = ("robot", "controller", "plant", "verdict", "verdict_detail")
PER_WALK = (*_TEXT, "landmark_names", "transitions", "verdict_time")
"""The log's fields that are not one row per sample."""
SIGNALS = ("time", "q", "qd", "qdd", "q_ref", "tau", "voltage", "current", "zmp", "com", "landmarks",
           "sole_placement", "base_placement", "ground_force", "sole_force", "period_sole_force", "period_sole_cop")
"""The logged signals, float arrays with one row per sample."""
LATER = ("period_sole_force", "period_sole_cop")
"""Signals a log saved before them lacks (it loads with NaN there)."""


@dataclass(frozen=True)
class WalkLog:
    """A simulated walk, sampled at the control period, every phase in order.

    The same fields, names and units for every robot. ``q`` is in the robot's
    own coordinates: (q1, ..., q7) about the stance sole for the thesis robot
    (welded base), base pose then joints for a floating-base robot.

    Attributes:
        robot: Registry name of the robot (``load_robot(log.robot)`` loads it).
        controller: The tracking law's name.
        plant: The plant that simulated it (``"welded"``, ``"constrained"``).
        time: [s], (N,), strictly increasing.
        q: Configurations (N, nq) [rad, m]; qd: velocities (N, nv) [rad/s, m/s].
        qdd: The accelerations the plant integrated (N, nv) [rad/s^2, m/s^2]: a
            simulation knows them; a real robot's log would not (identification
            differentiates q instead, Savitzky-Golay, :mod:`biped_pin.ident`).
        q_ref: The references (N, nq).
        tau: Actuated joint torques [N m], (N, nu).
        voltage, current: Armature voltages [V] and currents [A], (N, nu); NaN
            for a robot without a motor model.
        phase: ``"ss-right"``, ``"ss-left"`` (single support on that leg) or ``"ds"``, (N,).
        state: The state of Fig. 4.13 per sample, (N,).
        step_index: Which phase the sample belongs to, (N,).
        base_placement: World pose of the model's base (N, 4, 4): the stance sole
            (thesis), the identity (floating base, whose pose is in q).
        mirrored: Whether the model is the world's mirror image in y (the
            thesis robot with its left leg in support), (N,).
        sole_placement: World poses of the right and left soles (N, 2, 4, 4).
        ground_force: Total ground force on the robot, world [N], (N, 3).
        sole_force: The ground force on each sole, right then left, world [N], (N, 2, 3)
            (NaN where the plant cannot split it).
        sole_cop: Each sole's own centre of pressure on the floor, right then left,
            world [m], (N, 2, 3): in double support, where each foot presses; NaN
            where that sole does not press or the plant cannot split the wrench.
        period_sole_force, period_sole_cop: The same over the control period that starts
            at the sample (the mean of the simulator's steps in it, the CoP of their summed
            normal forces: what the floor gave back for the torques held over the period),
            (N, 2, 3); NaN where the plant does not step within a period (every plant but
            the floating robots' ``contact-3d``).
        zmp: The ZMP on the floor, world [m], (N, 3).
        zmp_margin: Signed distance of the ZMP inside the real support polygon
            (the stance sole's, or the hull of both in double support) [m], (N,).
        sagittal_margin: The same against the heel and toe edges only [m], (N,):
            the thesis's criterion (3.4)-(3.5).
        lateral_margin: Against the side edges only [m], (N,).
        lifted: Where the ground would have to pull (no ZMP exists) (N,); such
            samples carry margin -inf, never a good one.
        com: Whole-body centre of mass, world [m], (N, 3).
        cog_ref: The planner's point in the world: the thesis's torso point
            ("CoG"), the CoM reference of a floating-base robot [m], (N, 3).
        landmark_names: Names of the ``landmarks`` columns.
        landmarks: World positions of joints, soles and the torso point [m], (N, L, 3).
        transitions: (time [s], from, to) of the state machine, (T, 3).
        friction_needed: |F_t| / F_z of the stance sole (the total in double
            support) [-], (N,); inf where F_z <= 0.
        verdict: Does it walk: ``"walks"`` or the first failure's kind
            (:mod:`biped_pin.gait.verdict`).
        verdict_time: When it failed [s] (NaN when it walks).
        verdict_detail: What failed (which sole, which edge, by how much).
    """

    robot: str
    controller: str
    plant: str
    time: Array
    q: Array
    qd: Array
    qdd: Array
    q_ref: Array
    tau: Array
    voltage: Array
    current: Array
    phase: NDArray[np.str_]
    state: NDArray[np.int64]
    step_index: NDArray[np.int64]
    base_placement: Array
    mirrored: NDArray[np.bool_]
    sole_placement: Array
    ground_force: Array
    sole_force: Array
    sole_cop: Array
    period_sole_force: Array
    period_sole_cop: Array
    zmp: Array
    zmp_margin: Array
    sagittal_margin: Array
    lateral_margin: Array
    lifted: NDArray[np.bool_]
    com: Array
    cog_ref: Array
    landmark_names: NDArray[np.str_]
    landmarks: Array
    transitions: Array
    friction_needed: Array
    verdict: str
    verdict_time: float
    verdict_detail: str

    def __post_init__(self) -> None:
        n = np.shape(self.time)[0] if np.ndim(self.time) == 1 else -1
        if n < 1:
            raise InvalidInput(f"time has shape {np.shape(self.time)}, expected (N,) with N >= 1")
        for name in SIGNALS:
            v = getattr(self, name)
            if not (isinstance(v, np.ndarray) and np.issubdtype(v.dtype, np.number)) or np.iscomplexobj(v):
                raise InvalidInput(f"{name} is {type(v).__name__} of {getattr(v, 'dtype', '?')}, expected real numbers")
        if not (np.isfinite(self.time).all() and (np.diff(self.time) > 0).all()):
            raise InvalidInput("time is not finite and strictly increasing")
        if self.q.ndim != 2 or self.q_ref.shape != self.q.shape or self.tau.ndim != 2:
            raise InvalidInput(f"q has shape {self.q.shape} (q_ref {self.q_ref.shape}, tau {self.tau.shape}), "
                               "expected (N, nq) and (N, nu) arrays")
        if not isinstance(self.verdict_time, float):
            raise InvalidInput(f"verdict_time is {self.verdict_time!r}, expected a number [s]")
        for f in fields(self):
            if f.name in PER_WALK or f.name == "time":
                continue
            v = getattr(self, f.name)
            if np.shape(v)[:1] != (n,):
                raise InvalidInput(f"{f.name} has shape {np.shape(v)}, expected {n} rows (one per sample)")
        if np.shape(self.landmarks)[1:2] != (len(self.landmark_names),):
            raise InvalidInput(f"landmarks has shape {np.shape(self.landmarks)}, expected "
                               f"{len(self.landmark_names)} columns, one per landmark name")

    @property
    def walks(self) -> bool:
        """True when the verdict is ``walks``."""
        return self.verdict == "walks"

    def verdict_line(self) -> str:
        """``walks``, or ``tips (left sole, outer edge, ...) at t = 0.410 s``."""
        return "walks" if self.walks else f"{self.verdict} ({self.verdict_detail}) at t = {self.verdict_time:.3f} s"

    def landmark(self, name: str) -> Array:
        """World trajectory of one landmark (``"torso_point"``, ``"left_sole"``, ...) [m], (N, 3)."""
        names = list(self.landmark_names)
        if name not in names:
            raise InvalidInput(f"no landmark {name!r}; expected one of {names}")
        return self.landmarks[:, names.index(name)]

    @property
    def stance_leg(self) -> NDArray[np.str_]:
        """The leg in single support per sample (``"right"``, ``"left"``; ``""`` in double support)."""
        return np.array([p[3:] if p.startswith("ss-") else "" for p in self.phase])

    def touchdowns(self) -> list[tuple[float, str, Array]]:
        """(time [s], leg, world velocity [m/s] (3,)) of each swing sole as it lands: its
        velocity over the last two samples before it becomes a stance sole (or enters
        double support), by differences of the logged sole positions.
        """
        out = []
        j_of = {"right": 0, "left": 1}
        for k in np.flatnonzero(self.phase[1:] != self.phase[:-1]) + 1:
            before, after = str(self.phase[k - 1]), str(self.phase[k])
            if not before.startswith("ss-") or k < 2:
                continue
            swing = "left" if before == "ss-right" else "right"
            if after not in ("ds", f"ss-{swing}"):
                continue
            p = self.sole_placement[k - 2:k, j_of[swing], :3, 3]
            out.append((float(self.time[k - 1]), swing, (p[1] - p[0]) / float(self.time[k - 1] - self.time[k - 2])))
        return out

    def tracking_error(self) -> Array:
        """q - q_ref per sample on the joints (the base excluded) [rad], (N, nu)."""
        nu = self.tau.shape[1]
        return (self.q - self.q_ref)[:, -nu:]

    def min_margin(self, which: str = "zmp") -> tuple[float, float, str]:
        """(margin [m], time [s], phase) of the ZMP's closest approach to the support
        edge; ``which`` is ``"zmp"`` (the polygon), ``"sagittal"`` or ``"lateral"``.
        """
        m = {"zmp": self.zmp_margin, "sagittal": self.sagittal_margin, "lateral": self.lateral_margin}.get(which)
        if m is None:
            raise InvalidInput(f"which = {which!r}, expected 'zmp', 'sagittal' or 'lateral'")
        i = int(np.argmin(m))
        return float(m[i]), float(self.time[i]), str(self.phase[i])

    def covered(self) -> tuple[int, float, float]:
        """What the walk achieved, measured (the log ends at its verdict): (steps
        completed [-]: changes of support before the end, the CoM's horizontal travel
        [m] from the first sample to the last, the time walked [s]).
        """
        ss = np.char.startswith(self.phase.astype(str), "ss-")
        steps = max(int(np.unique(self.step_index[ss]).size) - 1, 0)
        travel = float(np.hypot(*(self.com[-1, :2] - self.com[0, :2])))
        return steps, travel, float(self.time[-1] - self.time[0])

    def sole_tilt(self) -> Array:
        """The largest tilt of a sole in contact (the stance sole; either in double
        support) per sample [rad], (N,): what a CoP pinned at an edge hides.
        """
        tilt = np.arccos(np.clip(self.sole_placement[:, :, 2, 2], -1.0, 1.0))
        ss = np.char.startswith(self.phase.astype(str), "ss-")
        stance = np.where(self.phase == "ss-left", 1, 0)
        return np.where(ss, tilt[np.arange(self.time.size), stance], tilt.max(axis=1))

    def time_at_edge(self, within: float = 1e-3) -> float:
        """How long [s] the ZMP (the CoP, in a contact plant) was within ``within`` [m]
        of its support polygon's edge or past it: a contact plant's margin cannot go
        negative, its CoP waits at the edge while the sole tips.
        """
        if self.time.size < 2:
            return 0.0
        dt = np.diff(self.time, append=2 * self.time[-1] - self.time[-2])
        m = self.zmp_margin
        return float(np.sum(dt[np.isfinite(m) & (m < within)]))

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the log as .npz, whole or not at all."""
        arrays = {f.name: np.asarray(getattr(self, f.name)) for f in fields(self)}
        with atomic_path(path, suffix=".npz") as tmp:
            np.savez_compressed(tmp, **arrays)  # type: ignore[arg-type]
        return Path(path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> WalkLog:
        """Read a log written by :meth:`save`.

        Raises:
            InvalidInput: Not a readable walk log (missing, truncated, a field
                missing or arrays of inconsistent lengths).
        """
        try:
            with open(path, "rb") as fh:
                if fh.read(4) != b"PK\x03\x04":
                    raise InvalidInput(f"{path}: not a walk log (not a .npz archive)")
            with np.load(path, allow_pickle=False) as z:
                kw = {f.name: z[f.name] for f in fields(cls) if f.name in z.files or f.name not in LATER}
            for k in LATER:
                kw.setdefault(k, np.full((np.shape(kw["time"])[0], 2, 3), np.nan))
            for k in SIGNALS:  # whole numbers are numbers: the walk's signals are floats
                if kw[k].dtype.kind in "iu":
                    kw[k] = kw[k].astype(np.float64)
        except InvalidInput:  # already says what is wrong (an InvalidInput is a ValueError too)
            raise
        except (OSError, KeyError, ValueError, EOFError) as exc:
            raise InvalidInput(f"{path}: not a walk log ({type(exc).__name__}: {exc})") from exc
        except Exception as exc:  # zipfile.BadZipFile and other archive errors
            raise InvalidInput(f"{path}: not a walk log ({type(exc).__name__}: {exc})") from exc
        for k in _TEXT:
            kw[k] = str(kw[k])
        try:
            kw["verdict_time"] = float(kw["verdict_time"])
        except (TypeError, ValueError) as exc:
            raise InvalidInput(f"{path}: not a walk log (verdict_time: {exc})") from exc
        try:
            return cls(**kw)
        except InvalidInput as exc:
            raise InvalidInput(f"{path}: not a consistent walk log: {exc}") from exc

    def save_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write the main signals as a flat CSV (one row per sample), whole or not at all."""
        nq, nu = self.q.shape[1], self.tau.shape[1]
        with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["time_s", "state", "step", "phase"]
                       + [f"q{j + 1}" for j in range(nq)] + [f"q{j + 1}_ref" for j in range(nq)]
                       + [f"tau{j + 1}_Nm" for j in range(nu)] + [f"V{j + 1}_V" for j in range(nu)]
                       + ["zmp_x_m", "zmp_y_m", "zmp_margin_m", "sagittal_margin_m", "lateral_margin_m",
                          "cog_ref_x_m", "cog_ref_y_m", "cog_ref_z_m", "com_x_m", "com_y_m", "com_z_m"])
            for k in range(self.time.size):
                w.writerow([f"{self.time[k]:.6f}", int(self.state[k]), int(self.step_index[k]), self.phase[k]]
                           + [f"{v:.9g}" for v in (*self.q[k], *self.q_ref[k], *self.tau[k], *self.voltage[k],
                                                   self.zmp[k, 0], self.zmp[k, 1], self.zmp_margin[k],
                                                   self.sagittal_margin[k], self.lateral_margin[k],
                                                   *self.cog_ref[k], *self.com[k])])
        return Path(path)


__all__ = ["PER_WALK", "WalkLog"]
