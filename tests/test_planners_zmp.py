"""The ZMP planners: footsteps, Kajita's preview control, and the ZMP-constrained LIPM QP."""

import dataclasses
import re

import numpy as np
import pytest

from biped_pin.errors import InfeasiblePlan, InvalidDesign, InvalidParameter
from biped_pin.planners.footsteps import Footstep, side_steps, straight, timeline, to_target
from biped_pin.planners.lipm_mpc import plan_lipm, preview_plan, resample
from biped_pin.planners.preview import KAJITA, cart_table, preview_gains, preview_track

SOLE = np.array([[0.1, 0.065], [-0.1, 0.065], [-0.1, -0.065], [0.1, -0.065]])  # Talos's rectangle [m]
RIGHT, LEFT = Footstep("right", 0.0, -0.1), Footstep("left", 0.0, 0.1)


def margins(plan, supports):
    """The ZMP's distance inside its support polygon at each sample [m], by the robot
    interface's polygon_margin (not the planner's own half-planes)."""
    from biped_pin.robot.support import polygon_margin

    out = []
    for t, p in zip(plan.time, plan.zmp):
        s = next((s for s in supports if s.start <= t < s.end), supports[-1])
        out.append(float(polygon_margin(p, s.polygon)))
    return np.array(out)


def test_kajitas_preview_gain_is_negligible_past_its_preview_time():
    """Kajita et al. 2003, Fig. 6 (z_c = 0.814 m, T = 5 ms, Qe = 1, R = 1e-6): the preview
    gain Gd(j) decays so that what lies beyond 1.6 s carries under 1 % of it (why the paper
    previews 1.6 s); its integral gain equals -Gd(1) by the servo form's construction."""
    long = preview_gains(KAJITA["dt"], KAJITA["height"], qe=KAJITA["qe"], r=KAJITA["r"], preview=4.0)
    k = int(round(1.6 / KAJITA["dt"]))
    assert np.abs(long.gd[k:]).sum() < 0.01 * np.abs(long.gd).sum()
    assert long.gd[0] == pytest.approx(-long.gi)
    assert np.argmax(np.abs(long.gd)) > 0  # the gain peaks ahead: the preview looks forward


def test_the_preview_controller_tracks_a_staircase_zmp_reference():
    """Kajita's Fig. 7 setting (the parameters above): a ZMP reference stepping 0.1 m every
    second. The ZMP settles on each stair (integral action: zero steady error), the CoM
    starts moving before the ZMP steps (the preview), and the ZMP is the cart-table's
    output c - (z_c / g) c''."""
    g = preview_gains(KAJITA["dt"], KAJITA["height"], qe=KAJITA["qe"], r=KAJITA["r"], preview=KAJITA["preview"])
    t = np.arange(0, 6, KAJITA["dt"])
    ref = 0.1 * np.clip(np.floor(t), 0, 3) * (t >= 2)
    plan = preview_track(g, ref)
    for stair in (2, 3, 4, 5.9):
        k = int(round((stair - 0.05) / KAJITA["dt"]))
        assert abs(plan.zmp[k] - ref[k]) < 2e-3, (stair, plan.zmp[k], ref[k])
    before = int(round(1.95 / KAJITA["dt"]))
    assert plan.state[before, 0] > 0.01  # the CoM already moves 50 ms before the first stair
    A, B, C = cart_table(KAJITA["dt"], KAJITA["height"])
    np.testing.assert_allclose(plan.zmp, plan.state @ C[0], atol=1e-12)


def test_the_qp_keeps_the_zmp_in_every_support_and_obeys_the_lipm_exactly():
    """Talos's sole, 4 steps of 0.2 m at 0.3 s single and 0.1 s double supports: at the
    QP's points (50 ms nodes and their midpoints) the ZMP keeps the 10 mm margin exactly;
    sampled at 1 ms, the cubic between them comes at most 0.1 mm closer (measured 0.08 mm;
    without the midpoint constraints 0.35 mm). The CoM obeys c'' = g / z_c (c - p)
    exactly and ends at rest."""
    sup = timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 4, 0.2), 0.3, 0.1, SOLE)
    plan = plan_lipm(sup, 0.85)
    assert margins(plan, sup)[1:].min() >= 0.01 - 1e-9
    fine = resample(plan, np.arange(0, plan.time[-1], 1e-3))
    assert margins(fine, sup).min() >= 0.0099
    np.testing.assert_allclose(fine.acc, 9.81 / 0.85 * (fine.com - fine.zmp), atol=1e-9)
    # The rates are the position's derivatives (central differences, 10 us, off the knots).
    t = np.arange(0.013, plan.time[-1] - 0.1, 0.05)
    h = 1e-5
    up, down, mid = resample(plan, t + h), resample(plan, t - h), resample(plan, t)
    np.testing.assert_allclose((up.com - down.com) / (2 * h), mid.vel, atol=1e-7)
    np.testing.assert_allclose((up.vel - down.vel) / (2 * h), mid.acc, atol=1e-6)
    np.testing.assert_allclose(plan.com[-1], sup[-1].zmp_to, atol=1e-9)
    np.testing.assert_allclose(plan.vel[-1], 0.0, atol=1e-9)
    np.testing.assert_allclose(fine.dcm, fine.com + fine.vel / np.sqrt(9.81 / 0.85), atol=1e-12)


def test_a_step_longer_than_the_support_allows_is_infeasible():
    """0.8 m steps at 0.3 s single supports with 20 ms double supports (2 s first and last
    ones): the ZMP cannot cross from one sole to the next in so short a double support on
    the QP's 50 ms steps, and the planner says so, naming the transfer and its double
    support (with 0.05 s double supports the same steps plan: tested below)."""
    import warnings

    sup = timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 2, 0.8), 0.3, 0.02, SOLE, first_ds=2.0, last_ds=2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the solver's own warning does not reach the user: the error says it
        with pytest.raises(InfeasiblePlan, match="0.825 m in a 0.02 s double support with 0.30 s single supports") \
                as err:
            plan_lipm(sup, 0.85)
    assert err.value.cause == "steps" and "longer double supports" in str(err.value)
    plan_lipm(timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 2, 0.8), 0.3, 0.05, SOLE, first_ds=2.0, last_ds=2.0), 0.85)


def test_preview_control_follows_the_reference_but_nothing_bounds_its_zmp():
    """At the same fast timing the preview plan (no constraints) lets the ZMP out of the
    supports where the QP keeps it 10 mm in."""
    sup = timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 4, 0.35), 0.6, 0.1, SOLE)
    assert margins(preview_plan(sup, 0.85), sup).min() < 0.0
    slow = timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 2, 0.2), 2.0, 2.0, SOLE)
    assert margins(preview_plan(slow, 0.85), slow).min() > 0.05


def test_footsteps_straight_sideways_and_to_a_target():
    steps = straight(RIGHT, LEFT, 3, 0.2)
    assert [s.side for s in steps] == ["left", "right", "left", "right"]
    assert [round(s.x, 9) for s in steps] == [0.2, 0.4, 0.6, 0.6]  # the last brings the feet together
    side = side_steps(RIGHT, LEFT, 2, 0.1)
    assert [s.side for s in side] == ["left", "right", "left", "right"] and side[-1].y == pytest.approx(0.1)
    turn = to_target(RIGHT, LEFT, 0.5, 0.2, 0.6, max_length=0.15, max_yaw=0.25)
    end = {s.side: s for s in turn[-2:]}
    mid = np.array([(end["left"].x + end["right"].x) / 2, (end["left"].y + end["right"].y) / 2])
    np.testing.assert_allclose(mid, [0.5, 0.2], atol=1e-12)
    assert end["left"].yaw == pytest.approx(0.6) and end["right"].yaw == pytest.approx(0.6)
    assert np.hypot(end["left"].x - end["right"].x, end["left"].y - end["right"].y) == pytest.approx(0.2)
    for a, b in zip(turn, turn[1:]):
        assert abs(b.yaw - a.yaw) <= 0.25 + 1e-12
    with pytest.raises(InvalidParameter):
        straight(RIGHT, LEFT, 0, 0.2)


@pytest.mark.parametrize("start", [1.0, 5.0, -3.0])
def test_the_preview_plan_is_the_same_walk_wherever_it_starts(start):
    """The same slow 2-step walk started at x = 0 and at x = start (and shifted sideways):
    the CoM, the ZMP and the margins are the same, shifted (they were 64.6 mm at 0 and
    -53.4 and -667 mm at 1 and 5 m: the summed law ran in world coordinates)."""
    def plan_at(x, y):
        R, L = Footstep("right", x, y - 0.1), Footstep("left", x, y + 0.1)
        sup = timeline(R, L, straight(R, L, 2, 0.2), 2.0, 2.0, SOLE)
        return preview_plan(sup, 0.85), sup

    home, sup0 = plan_at(0.0, 0.0)
    away, sup1 = plan_at(start, 0.5 * start)
    np.testing.assert_allclose(away.com - [start, 0.5 * start], home.com, atol=1e-9)
    np.testing.assert_allclose(away.zmp - [start, 0.5 * start], home.zmp, atol=1e-9)
    np.testing.assert_allclose(margins(away, sup1), margins(home, sup0), atol=1e-9)
    assert margins(home, sup0).min() > 0.06


def test_the_preview_gains_are_the_optimal_ones():
    """Kajita's case (z_c = 0.814 m, T = 5 ms, Qe = 1, R = 1e-6), checked two ways that do
    not use the code's Riccati solution: (1) P satisfies the Riccati equation of the
    augmented system and Gi, Gx, Gd follow from it by their definitions (explicit matrix
    powers); (2) the law's first 200 inputs on a staircase reference equal the optimum of
    the same cost over an 8 s horizon, solved as one least-squares problem in the input
    increments (no Riccati at all), to 0.3 %. A 1 % change of Gx fails both."""
    from scipy.linalg import solve_discrete_are

    dt, zc = KAJITA["dt"], KAJITA["height"]
    g = preview_gains(dt, zc, qe=KAJITA["qe"], r=KAJITA["r"], preview=KAJITA["preview"])
    A, B, C = cart_table(dt, zc)
    At = np.block([[np.eye(1), C @ A], [np.zeros((3, 1)), A]])
    Bt = np.vstack([C @ B, B])
    It = np.array([[1.0], [0.0], [0.0], [0.0]])
    Q = np.diag([KAJITA["qe"], 0.0, 0.0, 0.0])
    R = KAJITA["r"]
    P = solve_discrete_are(At, Bt, Q, np.array([[R]]))
    S = R + (Bt.T @ P @ Bt).item()
    K = (Bt.T @ P @ At) / S
    residual = At.T @ P @ At - P + Q - (At.T @ P @ Bt) @ (Bt.T @ P @ At) / S
    assert np.abs(residual).max() < 1e-8 * np.abs(P).max()
    np.testing.assert_allclose([g.gi, *g.gx[0]], K[0], rtol=1e-9)
    Ac = At - Bt @ K
    for j in (1, 2, 10, 100, 300):  # Gd(j) = -(R + Bt^T P Bt)^-1 Bt^T (Ac^T)^(j-1) P It; gd[j-1]
        expected = -(Bt.T @ np.linalg.matrix_power(Ac.T, j - 1) @ P @ It).item() / S
        assert g.gd[j - 1] == pytest.approx(expected, rel=1e-8, abs=1e-9 * abs(g.gd).max())

    # (2): the optimum over a long horizon, from rest, by least squares in du, against the
    # law with a 4 s preview (at 1.6 s a stair entering the window makes the law's jerk jump
    # by the truncated gains: the same gains, another horizon).
    g = preview_gains(dt, zc, qe=KAJITA["qe"], r=KAJITA["r"], preview=4.0)
    n, M = 200, int(round(8.0 / dt))
    t = np.arange(M) * dt
    ref = 0.1 * np.clip(np.floor(t - 0.5), 0, 4) * (t >= 1.5)
    # zmp_k = C x_k, x_{k+1} = A x_k + B u_k, u_k = sum_{i<=k} du_i: zmp is linear in du,
    # zmp = G du with G[k, i] = step[k - i], the zmp's response to a unit step of u.
    from scipy.linalg import toeplitz

    step, x = np.zeros(M), np.zeros(3)
    for m in range(1, M):
        x = A @ x + B[:, 0]
        step[m] = (C @ x).item()
    G = toeplitz(step, np.zeros(M))
    lhs = np.vstack([np.sqrt(KAJITA["qe"]) * G, np.sqrt(R) * np.eye(M)])
    rhs = np.concatenate([np.sqrt(KAJITA["qe"]) * ref, np.zeros(M)])
    du = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    optimal_u = np.cumsum(du)[:n]
    law = preview_track(g, ref)
    law_u = np.diff(law.state[:, 2])[:n] / dt  # the held jerk of each period
    scale = np.abs(optimal_u).max()
    assert np.abs(law_u - optimal_u).max() < 3e-3 * scale


@pytest.mark.parametrize("dt", [0.05, 0.02])
def test_the_sparse_qp_is_the_dense_qp(dt):
    """The sparse form (states as variables, PIQP's interior point) and the dense one (the
    jerks only, DAQP's active set) minimise the same objective under the same constraints:
    the same plan, to 1e-8 m (measured 1.6e-11 m in the CoM, 3.5e-10 m in the ZMP on this
    case), at two step sizes."""
    sup = timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 4, 0.2), 0.3, 0.1, SOLE)
    dense, sparse = plan_lipm(sup, 0.85, dt=dt, solver="dense"), plan_lipm(sup, 0.85, dt=dt)
    np.testing.assert_allclose(sparse.com, dense.com, atol=1e-8)
    np.testing.assert_allclose(sparse.zmp, dense.zmp, atol=1e-8)
    np.testing.assert_allclose(sparse.jerk, dense.jerk, atol=1e-4)  # [m/s^3]: jerks of tens
    with pytest.raises(InvalidDesign, match="solver"):
        plan_lipm(sup, 0.85, solver="guess")


def test_the_first_and_last_double_supports_are_set_apart_and_the_plan_ends_at_rest_after_the_last():
    """first_ds and last_ds set the timeline's first and last double supports (the others
    keep ds). The QP ends between the feet at rest exactly; preview control, which has no
    end condition, comes to rest only as the last double support lasts: its CoM ends 31,
    11 and 3.6 mm from the midpoint after 0.2, 1 and 2 s (measured), under 5 mm after 2 s."""
    steps = straight(RIGHT, LEFT, 4, 0.2)
    sup = timeline(RIGHT, LEFT, steps, 0.6, 0.2, SOLE, first_ds=1.5, last_ds=1.0)
    ds = [s.end - s.start for s in sup if s.phase == "ds"]
    assert ds[0] == pytest.approx(1.5) and ds[-1] == pytest.approx(1.0)
    assert ds[1:-1] == pytest.approx([0.2] * (len(ds) - 2))
    assert sup[-1].end == pytest.approx(1.5 + 5 * 0.6 + 4 * 0.2 + 1.0)
    plan = plan_lipm(sup, 0.85)
    np.testing.assert_allclose(plan.com[-1], sup[-1].zmp_to, atol=1e-6)
    np.testing.assert_allclose(plan.vel[-1], 0.0, atol=1e-6)
    off = []
    for last in (0.2, 1.0, 2.0):
        s_ = timeline(RIGHT, LEFT, steps, 0.6, 0.2, SOLE, first_ds=1.5, last_ds=last)
        off.append(np.linalg.norm(preview_plan(s_, 0.85).com[-1] - s_[-1].zmp_to))
    assert off[0] > off[1] > off[2] and off[2] < 0.005
    with pytest.raises(InvalidParameter, match="last_ds"):
        timeline(RIGHT, LEFT, steps, 0.6, 0.2, SOLE, last_ds=0.0)


def test_a_qp_the_solver_does_not_finish_is_said_so_not_called_infeasible(monkeypatch):
    """PIQP stopped by its iteration limit: the error names the solver's status, not the
    timing's infeasibility (which is only said when PIQP proves it)."""
    from biped_pin.planners import lipm_sparse

    sup = timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 2, 0.2), 0.6, 0.2, SOLE)
    monkeypatch.setattr(lipm_sparse, "MAX_ITER", 2)
    with pytest.raises(InfeasiblePlan, match="PIQP: PIQP_MAX_ITER_REACHED after 2 iterations"):
        plan_lipm(sup, 0.85)


@pytest.mark.parametrize("solver", ["sparse", "dense"])
def test_a_request_no_qp_can_take_is_refused_before_any_work_naming_the_value(solver):
    """An infinite or too long step, an infinite height, no supports, a starting position
    of the wrong shape or not finite, a support whose polygon is not finite: each named in
    a typed error (they reached the solvers as raw errors, a PIQP status or a NaN plan)."""
    sup = timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 2, 0.2), 0.6, 0.2, SOLE)
    cases = [(dict(dt=np.inf), "dt inf s"), (dict(dt=100.0), "dt = 100.0 s: expected at most"),
             (dict(height=np.inf), "height inf m"), (dict(start=np.zeros(3)), "start = "),
             (dict(start=np.array([0.0, np.nan])), "start = ")]
    for kw, text in cases:
        args = dict(height=0.85) | kw
        with pytest.raises(InvalidDesign, match=re.escape(text)):
            plan_lipm(sup, solver=solver, **args)
    with pytest.raises(InvalidDesign, match="no supports"):
        plan_lipm([], 0.85, solver=solver)
    bad = list(sup)
    bad[1] = dataclasses.replace(bad[1], polygon=np.full_like(bad[1].polygon, np.nan))
    with pytest.raises(InvalidDesign, match="support 1"):
        plan_lipm(bad, 0.85, solver=solver)


def test_the_infeasible_plan_s_message_holds_without_a_double_support():
    """A walk of single supports only has no transfer to name: the message says 0 m and the
    last support's length, it does not fail building itself."""
    from biped_pin.planners.lipm_plan import infeasible

    sup = [s for s in timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 2, 0.2), 0.6, 0.2, SOLE) if s.phase != "ds"]
    err = infeasible(sup, 0.01, 0.85)
    assert isinstance(err, InfeasiblePlan) and "longest transfer is 0.000 m" in str(err)
    assert "0.000 m with 0.60 s single supports" in str(err)


@pytest.mark.parametrize("solver", ["sparse", "dense"])
def test_the_infeasible_plan_says_whether_the_steps_or_only_the_stop_cannot_be(solver):
    """Talos-like 0.3 m steps at 0.6 s / 0.1 s: with a last double support of 0.1 s the plan
    exists, with 0.05 s it does not, and the error names the last support as the cause (the
    end's DCM can be held in it, not brought to rest). 0.8 m steps at 0.3 s / 0.02 s stay
    infeasible with 3 s first and last double supports, and the error names the transfer."""
    def walk_of(length, ss, ds, last):
        return timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 4, length), ss, ds, SOLE, last_ds=last)

    plan_lipm(walk_of(0.3, 0.6, 0.1, 0.1), 0.85, solver=solver)
    with pytest.raises(InfeasiblePlan, match=re.escape("the steps alone are feasible, the last support (0.05 s) is "
                                                       "too short to stop the CoM")):
        plan_lipm(walk_of(0.3, 0.6, 0.1, 0.05), 0.85, solver=solver)
    with pytest.raises(InfeasiblePlan, match=re.escape("the longest transfer is 0.825 m in a 0.02 s double support")) \
            as err:
        plan_lipm(timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 4, 0.8), 0.3, 0.02, SOLE, first_ds=3.0, last_ds=3.0),
                  0.85, solver=solver)
    assert "a longer last double support" not in str(err.value) and err.value.cause == "steps"


@pytest.mark.parametrize("solver", ["sparse", "dense"])
def test_a_first_double_support_too_short_to_leave_is_named_not_the_steps(solver):
    """From rest, 1 cm steps at 0.6 s / 0.1 s cannot start with a 0.05 s first double
    support (the CoM cannot get over the first stance sole in time) and can with 0.5 s: the
    error names the first double support; with the last one too short as well, both."""
    def walk_of(first, last):
        return timeline(RIGHT, LEFT, straight(RIGHT, LEFT, 4, 0.01), 0.6, 0.1, SOLE, first_ds=first, last_ds=last)

    plan_lipm(walk_of(0.5, 0.1), 0.85, solver=solver)
    with pytest.raises(InfeasiblePlan, match=re.escape("the first double support (0.05 s) is too short to bring the "
                                                       "CoM over the first stance sole")) as err:
        plan_lipm(walk_of(0.05, 0.1), 0.85, solver=solver)
    assert err.value.cause == "start" and "last support" not in str(err.value)
    with pytest.raises(InfeasiblePlan, match=re.escape("and the last support (0.01 s) too short")) as err:
        plan_lipm(walk_of(0.05, 0.01), 0.85, solver=solver)
    assert err.value.cause == "start and stop"
