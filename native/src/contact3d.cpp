// biped-pin's compiled MuJoCo contact plant: the closed loop of
// biped_pin/sim/contact_floating.py::FloatingContactPlant._run under the law "wbc"
// (wbc_law.hpp), MuJoCo stepped through its C API on the model and data the Python
// plant built (the same mjModel and mjData, by address), its warnings read after every
// step as the Python loop reads them, the soles' wrenches from MuJoCo's contacts as
// biped_pin/sim/contact_forces.py::sole_wrenches computes them. The Python loop stays
// the reference; tests compare the two.
//
// Units: q [rad or m], v [rad/s or m/s], t [s], tau [N m], forces [N], lengths [m].

#include <Python.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <mujoco/mujoco.h>
#include <pinocchio/serialization.hpp>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "arrays.hpp"
#include "mujoco_contact.hpp"
#include "plan_reference.hpp"
#include "wbc_law.hpp"

namespace nb = nanobind;
using biped_pin::In1;
using biped_pin::In2;
using biped_pin::Mat;
using biped_pin::owned_array;
using biped_pin::Vec;
using InI = biped_pin::In<int, 1>;

namespace {

void check(bool ok, const std::string &what) {
  if (!ok) throw std::invalid_argument(what);
}

double num(const nb::dict &d, const char *key) { return nb::cast<double>(d[key]); }
Vec vec(const nb::dict &d, const char *key) {
  const In1 a = nb::cast<In1>(d[key]);
  return Eigen::Map<const Vec>(a.data(), static_cast<long>(a.shape(0)));
}
Mat mat(const nb::dict &d, const char *key) {
  const In2 a = nb::cast<In2>(d[key]);
  return Eigen::Map<const Mat>(a.data(), static_cast<long>(a.shape(0)), static_cast<long>(a.shape(1)));
}

biped_pin::WbcParams params(const nb::dict &d) {
  biped_pin::WbcParams p;
  p.w_com = num(d, "com"), p.w_swing = num(d, "swing"), p.w_base = num(d, "base"), p.w_posture = num(d, "posture");
  p.w_momentum = num(d, "momentum"), p.w_force = num(d, "force"), p.w_acc = num(d, "acceleration");
  p.w_com_recovery = num(d, "com_recovery");
  p.kp_swing = num(d, "kp_swing"), p.kv_swing = num(d, "kv_swing"), p.kp_base = num(d, "kp_base");
  p.kv_base = num(d, "kv_base"), p.kp_posture = num(d, "kp_posture"), p.kv_posture = num(d, "kv_posture");
  p.kv_contact = num(d, "kv_contact"), p.kv_momentum = num(d, "kv_momentum");
  p.fid[0] = nb::cast<int>(d["fid_right"]), p.fid[1] = nb::cast<int>(d["fid_left"]);
  p.mass = num(d, "mass"), p.weight = num(d, "weight");
  p.effort = vec(d, "effort"), p.speed = vec(d, "speed"), p.pos_lo = vec(d, "pos_lo"), p.pos_hi = vec(d, "pos_hi");
  p.headroom = num(d, "headroom"), p.speed_horizon = num(d, "speed_horizon"), p.no_bound = num(d, "no_bound");
  const char *G[3] = {"G_right", "G_left", "G_both"}, *h[3] = {"h_right", "h_left", "h_both"};
  for (int i = 0; i < 3; ++i) p.sole_G[i] = mat(d, G[i]), p.sole_h[i] = vec(d, h[i]);
  const char *Gr[3] = {"G_right_recovery", "G_left_recovery", "G_both_recovery"},
             *hr[3] = {"h_right_recovery", "h_left_recovery", "h_both_recovery"};
  for (int i = 0; i < 3; ++i) p.recovery_G[i] = mat(d, Gr[i]), p.recovery_h[i] = vec(d, hr[i]);
  p.force_w[0] = vec(d, "force_w1"), p.force_w[1] = vec(d, "force_w2");
  p.omega = num(d, "omega"), p.k_dcm = num(d, "k_dcm"), p.kp_z = num(d, "kp_z"), p.kv_z = num(d, "kv_z");
  p.adjust = nb::cast<bool>(d["adjust"]);
  const Vec room = vec(d, "room"), reach = vec(d, "reach");
  p.room[0] = room[0], p.room[1] = room[1], p.reach[0] = reach[0], p.reach[1] = reach[1];
  p.inward = num(d, "inward");
  p.touch_height = num(d, "touch_height"), p.landing_speed = num(d, "landing_speed");
  p.late_limit = num(d, "late_limit"), p.force_ramp = num(d, "force_ramp"), p.landing_freeze = num(d, "landing_freeze");
  p.recovery_error = num(d, "recovery_error");
  p.corners[0] = mat(d, "corners_right"), p.corners[1] = mat(d, "corners_left");
  return p;
}

// StateMap of contact_floating.py: Pinocchio's (q, v) from MuJoCo's (qpos, qvel).
struct StateMap {
  const int *pin_q, *pin_v, *mj_q, *mj_v;
  long joints, nq, nv;
  void to_pin(const mjData *d, const double *R, Vec &q, Vec &v) const {
    q.head<3>() = Eigen::Map<const Eigen::Vector3d>(d->qpos);
    q.segment<3>(3) = Eigen::Map<const Eigen::Vector3d>(d->qpos + 4);
    q[6] = d->qpos[3];
    for (int i = 0; i < 3; ++i) v[i] = R[i] * d->qvel[0] + R[3 + i] * d->qvel[1] + R[6 + i] * d->qvel[2];
    v.segment<3>(3) = Eigen::Map<const Eigen::Vector3d>(d->qvel + 3);
    for (long j = 0; j < joints; ++j) q[pin_q[j]] = d->qpos[mj_q[j]], v[pin_v[j]] = d->qvel[mj_v[j]];
  }
  // d/dt (R^T v_world) = R^T a_world - omega x v_local
  void acceleration_to_pin(const mjData *d, const double *R, double *a) const {
    const double *w = d->qvel + 3;
    double vl[3], al[3];
    for (int i = 0; i < 3; ++i) {
      vl[i] = R[i] * d->qvel[0] + R[3 + i] * d->qvel[1] + R[6 + i] * d->qvel[2];
      al[i] = R[i] * d->qacc[0] + R[3 + i] * d->qacc[1] + R[6 + i] * d->qacc[2];
    }
    a[0] = al[0] - (w[1] * vl[2] - w[2] * vl[1]);
    a[1] = al[1] - (w[2] * vl[0] - w[0] * vl[2]);
    a[2] = al[2] - (w[0] * vl[1] - w[1] * vl[0]);
    for (int i = 3; i < 6; ++i) a[i] = d->qacc[i];
    for (long j = 0; j < joints; ++j) a[pin_v[j]] = d->qacc[mj_v[j]];
  }
};

// The Python loop's _control: the torque applied, then `substeps` MuJoCo steps; the
// number of steps done at the first warning or non-finite acceleration (0: none).
int steps(const mjModel *m, mjData *d, const Vec &tau, const int *act, int substeps, const int *geom_foot = nullptr,
          biped_pin::PeriodWrench *period = nullptr) {
  for (long j = 0; j < tau.size(); ++j) d->ctrl[act[j]] = tau[j];
  return biped_pin::advance(m, d, substeps, geom_foot, period);
}

}  // namespace

// The stand and the walk; see biped_pin/sim/native_contact.py::run for the arguments.
nb::tuple simulate_contact3d(const std::string &archive, std::uintptr_t model_address, std::uintptr_t data_address,
                             const nb::dict &law_params, In1 times, In1 plan_time, In2 plan_q, In2 plan_v, In2 plan_a,
                             InI which, In1 phase_start, In1 phase_end, InI phase_sides, InI phase_lifting,
                             InI pin_q, InI pin_v, InI mj_q, InI mj_v, InI act, InI geom_foot, int base,
                             int substeps, int n_stand, double standing_limit, In1 push,
                             nb::object progress) {
  pinocchio::Model pm;
  pm.loadFromString(archive);
  const mjModel *m = reinterpret_cast<const mjModel *>(model_address);
  mjData *d = reinterpret_cast<mjData *>(data_address);
  const long nq = pm.nq, nv = pm.nv, n_act = nv - 6, n_plan = static_cast<long>(plan_time.shape(0));
  const long N = static_cast<long>(times.shape(0)), n_phase = static_cast<long>(phase_start.shape(0));
  check(n_plan >= 2 && plan_q.shape(0) == size_t(n_plan) && plan_q.shape(1) == size_t(nq) &&
            plan_v.shape(0) == size_t(n_plan) && plan_v.shape(1) == size_t(nv) && plan_a.shape(0) == size_t(n_plan) &&
            plan_a.shape(1) == size_t(nv) && which.shape(0) == size_t(n_plan),
        "the plan: expected (n, nq), (n, nv), (n, nv) and n phase indices, n >= 2");
  check(phase_end.shape(0) == size_t(n_phase) && phase_sides.shape(0) == size_t(n_phase) &&
            phase_lifting.shape(0) == size_t(n_phase), "the phases: expected one start, end, sides, lifting each");
  check(pin_q.shape(0) == size_t(n_act) && act.shape(0) == size_t(n_act), "the state map: one entry per joint");
  check(geom_foot.shape(0) == size_t(m->ngeom) && base >= 0 && base < m->nbody && m->nv == nv,
        "the MuJoCo model does not match: geoms, base body or dofs");
  check(push.shape(0) == 0 || push.shape(0) == 5, "push: expected () or (start, end, fx, fy, fz)");
  for (long i = 0; i < n_plan; ++i) check(which.data()[i] >= 0 && which.data()[i] < n_phase, "which: a phase index");
  biped_pin::WbcLaw law(pm, params(law_params));
  const StateMap smap{pin_q.data(), pin_v.data(), mj_q.data(), mj_v.data(), n_act, nq, nv};
  const Vec effort = pm.effortLimit.tail(n_act);
  const biped_pin::PlanReference plan{pm, plan_q.data(), plan_v.data(), plan_a.data(), n_plan, nq, nv,
                                      plan_time.data()[0], plan_time.data()[1] - plan_time.data()[0], plan_time.data()};
  auto index = [&](double t) { return plan.index(t); };
  Vec q(nq), v(nv), qr(nq), vr(nv), ar(nv), tau(n_act);
  auto at = [&](double t) { plan.at(t, qr, vr, ar); };
  const double *R = d->xmat + 9 * base;
  auto interrupted = []() {
    if (PyErr_CheckSignals() != 0) throw nb::python_error();
  };

  // The stand: both soles, the plan's first posture held, no clock.
  const Vec hold_q = Eigen::Map<const Vec>(plan_q.data(), nq), zero = Vec::Zero(nv);
  auto stand_force = owned_array({2, 3}, 0.0);
  for (int s = 0; s < n_stand; ++s) {
    if (s % 100 == 0) interrupted();
    smap.to_pin(d, R, q, v);
    tau = law.torque(q, v, hold_q, zero, zero, biped_pin::RIGHT_SOLE | biped_pin::LEFT_SOLE, nullptr, -1);
    const int bad = steps(m, d, tau.cwiseMax(-effort).cwiseMin(effort), act.data(), substeps);
    if (bad) return nb::make_tuple(0, 1, s, bad, stand_force, law.failures());
    double cop[6], zmp[3];
    biped_pin::sole_wrenches(m, d, geom_foot.data(), stand_force.data(), cop, zmp);
    const double *F = stand_force.data();
    const double total = std::sqrt(std::pow(F[0] + F[3], 2) + std::pow(F[1] + F[4], 2) + std::pow(F[2] + F[5], 2));
    if (!(total <= standing_limit) || !(F[2] > 0.0) || !(F[5] > 0.0))
      return nb::make_tuple(0, 2, s, 0, stand_force, law.failures());
  }

  auto Q = owned_array({size_t(N), size_t(nq)}), V = owned_array({size_t(N), size_t(nv)});
  auto A = owned_array({size_t(N), size_t(nv)}), Qr = owned_array({size_t(N), size_t(nq)});
  auto T = owned_array({size_t(N), size_t(n_act)}), F = owned_array({size_t(N), 2, 3});
  auto C = owned_array({size_t(N), 2, 3}, std::nan("")), Z = owned_array({size_t(N), 3});
  auto S = owned_array<std::int64_t>({size_t(N)}, 0);
  auto Fm = owned_array({size_t(N), 2, 3}), Cm = owned_array({size_t(N), 2, 3}, std::nan(""));
  long k = N, bad_tick = -1;
  int bad = 0;
  for (long j = 0; j < N; ++j) {
    if (j % 100 == 0) interrupted();
    const double t = times.data()[j];
    const long i = index(t);
    const int ph = which.data()[i];
    S.data()[j] = ph;
    at(t);
    smap.to_pin(d, R, q, v);
    for (long c = 0; c < nq; ++c) Q.data()[j * nq + c] = q[c], Qr.data()[j * nq + c] = qr[c];
    for (long c = 0; c < nv; ++c) V.data()[j * nv + c] = v[c];
    biped_pin::sole_wrenches(m, d, geom_foot.data(), F.data() + 6 * j, C.data() + 6 * j, Z.data() + 3 * j);
    if (push.shape(0) == 5) {
      const bool on = push.data()[0] <= t && t < push.data()[1];
      for (int c = 0; c < 3; ++c) d->xfrc_applied[6 * base + c] = on ? push.data()[2 + c] : 0.0;
    }
    const double clock[3] = {t, phase_start.data()[ph], phase_end.data()[ph]};
    tau = law.torque(q, v, qr, vr, ar, phase_sides.data()[ph], clock, phase_lifting.data()[ph]);
    tau = tau.cwiseMax(-effort).cwiseMin(effort);
    for (long c = 0; c < n_act; ++c) T.data()[j * n_act + c] = tau[c];
    biped_pin::PeriodWrench period;
    bad = steps(m, d, tau, act.data(), substeps, geom_foot.data(), &period);
    period.mean(Fm.data() + 6 * j, Cm.data() + 6 * j);
    smap.acceleration_to_pin(d, R, A.data() + j * nv);
    if (bad) {  // the run ends at MuJoCo's first warning
      for (long c = 0; c < nv; ++c) A.data()[j * nv + c] = std::nan("");
      k = j + 1, bad_tick = j;
      break;
    }
    if ((j + 1 == N || which.data()[index(times.data()[j + 1])] != ph))
      progress(ph + 1, n_phase);
  }
  return nb::make_tuple(k, bad ? 3 : 0, bad_tick, bad, stand_force, law.failures(), Q, V, A, Qr, T, S, F, C, Z, Fm,
                        Cm);
}

NB_MODULE(contact3d, mod) {
  mod.doc() = "biped-pin's compiled MuJoCo contact plant (the whole-body QP with the DCM stabiliser)";
  mod.attr("PIN_VERSION") = BIPED_PIN_PIN_VERSION;
  mod.attr("DAQP_VERSION") = BIPED_PIN_DAQP_VERSION;
  mod.attr("MUJOCO_VERSION") = mjVERSION_HEADER;  // the headers built against (mujoco.mj_version() at run time)
  mod.def("simulate_contact3d", &simulate_contact3d,
          "The MuJoCo contact plant's stand and walk under the whole-body QP with the DCM stabiliser.");
}
