// biped-pin's compiled MuJoCo contact plant for the thesis robot: the closed loop of
// biped_pin/sim/contact.py::ContactPlant._run (its stand, then each phase's law on the
// stance leg's coordinates) under the thesis's four laws with Table 4.1's motors
// (welded_law.hpp), MuJoCo stepped through its C API on the model and data the Python
// plant built (by address), its warnings read after every step, the soles' wrenches
// from its contacts (mujoco_contact.hpp). The Python loop stays the reference; tests
// compare the two.
//
// Units: q [rad], qd [rad/s], t [s], voltages [V] (torques [N m] for ideal actuators),
// forces [N], lengths [m].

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
#include "welded_law.hpp"

namespace nb = nanobind;
using biped_pin::In1;
using biped_pin::In2;
using biped_pin::owned_array;
using InI = biped_pin::In<int, 1>;
using Vec = Eigen::VectorXd;

namespace {

void check(bool ok, const std::string &what) {
  if (!ok) throw std::invalid_argument(what);
}

Vec vec(const In1 &a, long n, const char *name) {
  check(static_cast<long>(a.shape(0)) == n, std::string(name) + ": expected " + std::to_string(n) + " values");
  return Eigen::Map<const Vec>(a.data(), n);
}

}  // namespace

// The stand and the walk; see biped_pin/sim/native_planar.py::run for the arguments.
nb::tuple simulate_contact_planar(const std::string &law_archive, std::uintptr_t model_address,
                                  std::uintptr_t data_address, int law_kind, In1 kp_, In1 kv_, In1 ki_, In1 damp_,
                                  bool ideal, In1 rf_, In1 arm_, In1 inv_, In1 kbr_, In1 vmax_, bool limited, In1 gV_,
                                  In1 t_log, In1 t_law, In2 q_ref, In2 qd_ref, In2 qdd_ref, InI phase, InI left_,
                                  In1 blend_t, In1 blend_T, In2 phase_q0, InI site, InI geom_foot, int nroot,
                                  int nvroot, int substeps, int n_stand, double stand_dt, double standing_limit,
                                  In1 hold_, int torso, In1 push, nb::object progress) {
  pinocchio::Model lm;
  lm.loadFromString(law_archive);
  const mjModel *m = reinterpret_cast<const mjModel *>(model_address);
  mjData *d = reinterpret_cast<mjData *>(data_address);
  const long nv = 7;
  check(lm.nv == nv && lm.nq == nv && m->nu == nv && m->nv == nvroot + nv && m->nq == nroot + nv,
        "the thesis robot's seven joints, in the law's model and in MuJoCo's, are expected");
  const long N = static_cast<long>(t_log.shape(0)), n_phase = static_cast<long>(phase_q0.shape(0));
  check(N >= 1 && t_law.shape(0) == size_t(N) && phase.shape(0) == size_t(N) && left_.shape(0) == size_t(N) &&
            blend_t.shape(0) == size_t(N) && blend_T.shape(0) == size_t(N),
        "the walk: one time, law time, phase, stance and blend per tick");
  for (const In2 *a : {&q_ref, &qd_ref, &qdd_ref})
    check(a->shape(0) == size_t(N) && a->shape(1) == size_t(nv), "the references: expected (ticks, 7)");
  check(phase_q0.shape(1) == size_t(nv), "phase_q0: expected (phases, 7)");
  for (long j = 0; j < N; ++j) check(phase.data()[j] >= 0 && phase.data()[j] < n_phase, "phase: a phase index");
  check(site.shape(0) == 2 && site.data()[0] >= 0 && site.data()[0] < m->nsite && site.data()[1] >= 0 &&
            site.data()[1] < m->nsite, "site: the two soles' sites");
  check(geom_foot.shape(0) == size_t(m->ngeom), "geom_foot: one entry per geom");
  check(push.shape(0) == 0 || (push.shape(0) == 5 && torso >= 0 && torso < m->nbody),
        "push: expected () or (start, end, fx, fy, fz) and the torso's body");
  biped_pin::WeldedLaw law(law_kind, lm, vec(kp_, nv, "kp"), vec(kv_, nv, "kv"), vec(ki_, nv, "ki"),
                           vec(damp_, nv, "damping"), ideal, vec(rf_, nv, "rf"), vec(arm_, nv, "armature"),
                           vec(inv_, nv, "inv"), vec(kbr_, nv, "kbr"), vec(vmax_, nv, "v_max"), limited);
  const Vec gV = vec(gV_, nv, "gV"), hold = vec(hold_, nv, "hold"), zero = Vec::Zero(nv);
  auto interrupted = []() {
    if (PyErr_CheckSignals() != 0) throw nb::python_error();
  };
  Vec q(nv), qd(nv), rq(nv), rv(nv), ra(nv), landed = Vec::Zero(nv), ctrl(nv);

  // The stand (ContactPlant._stand): the start posture held under the law, right sole in support.
  auto stand_force = owned_array({2, 3}, 0.0);
  law.reset();
  for (int s = 0; s < n_stand; ++s) {
    if (s % 100 == 0) interrupted();
    q = Eigen::Map<const Vec>(d->qpos + nroot, nv), qd = Eigen::Map<const Vec>(d->qvel + nvroot, nv);
    law.torque(s * stand_dt, q, qd, hold, zero, zero);
    law.voltage(qd);
    ctrl = gV.cwiseProduct(law.V);
    for (long i = 0; i < nv; ++i) d->ctrl[i] = ctrl[i];
    const int bad = biped_pin::advance(m, d, substeps);
    if (bad) return nb::make_tuple(0, 1, s, bad, stand_force);
    double cop[6], zmp[3];
    biped_pin::sole_wrenches(m, d, geom_foot.data(), stand_force.data(), cop, zmp);
    const double *F = stand_force.data();
    const double x = F[0] + F[3], y = F[1] + F[4], z = F[2] + F[5];
    if (!(std::sqrt(x * x + y * y + z * z) <= standing_limit) || !(F[2] > 0.0))
      return nb::make_tuple(0, 2, s, 0, stand_force);
  }

  auto Q = owned_array({size_t(N), size_t(nv)}), QD = owned_array({size_t(N), size_t(nv)});
  auto QDD = owned_array({size_t(N), size_t(nv)}), QR = owned_array({size_t(N), size_t(nv)});
  auto VV = owned_array({size_t(N), size_t(nv)}), B = owned_array({size_t(N), 4, 4});
  auto F = owned_array({size_t(N), 2, 3}), C = owned_array({size_t(N), 2, 3}, std::nan("")), Z = owned_array({size_t(N), 3});
  for (long j = 0; j < N; ++j) {
    if (j % 100 == 0) interrupted();
    const int ph = phase.data()[j];
    const bool first = j == 0 || phase.data()[j - 1] != ph, left = left_.data()[j] != 0;
    if (first) law.reset();  // each phase's law starts afresh (Controller.reset)
    for (long i = 0; i < nv; ++i) {
      const long src = left ? nv - 1 - i : i;  // the left stance's coordinates: -(q7, ..., q1) (2.39)
      q[i] = left ? -d->qpos[nroot + src] : d->qpos[nroot + src];
      qd[i] = left ? -d->qvel[nvroot + src] : d->qvel[nvroot + src];
    }
    rq = Eigen::Map<const Vec>(q_ref.data() + j * nv, nv), rv = Eigen::Map<const Vec>(qd_ref.data() + j * nv, nv);
    ra = Eigen::Map<const Vec>(qdd_ref.data() + j * nv, nv);
    const double T = blend_T.data()[j];
    if (T >= 0.0) {  // contact.py's landing_blend
      if (first) landed = q - Eigen::Map<const Vec>(phase_q0.data() + ph * nv, nv);
      const double tb = blend_t.data()[j], u = T > 0 ? std::min(tb / T, 1.0) : 1.0;
      const double w = 1.0 - std::pow(u, 3) * ((10.0 - 15.0 * u) + 6.0 * std::pow(u, 2));
      const double dw = u < 1.0 ? -30.0 * std::pow(u, 2) * std::pow(1.0 - u, 2) / T : 0.0;
      const double ddw = u < 1.0 ? -60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / std::pow(T, 2) : 0.0;
      rq = rq + w * landed, rv = rv + dw * landed, ra = ra + ddw * landed;
    }
    law.torque(t_law.data()[j], q, qd, rq, rv, ra);
    law.voltage(qd);
    for (long i = 0; i < nv; ++i) {
      Q.data()[j * nv + i] = q[i], QD.data()[j * nv + i] = qd[i], QR.data()[j * nv + i] = rq[i];
      VV.data()[j * nv + i] = law.V[i];
    }
    const int st = site.data()[left ? 1 : 0];
    double *b = B.data() + 16 * j;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) b[4 * r + c] = (r == 3) ? (c == 3 ? 1.0 : 0.0) : (c == 3 ? d->site_xpos[3 * st + r] : d->site_xmat[9 * st + 3 * r + c]);
    biped_pin::sole_wrenches(m, d, geom_foot.data(), F.data() + 6 * j, C.data() + 6 * j, Z.data() + 3 * j);
    ctrl = gV.cwiseProduct(law.V);
    for (long i = 0; i < nv; ++i) d->ctrl[i] = left ? -ctrl[nv - 1 - i] : ctrl[i];
    if (push.shape(0) == 5) {
      const bool on = push.data()[0] <= t_log.data()[j] && t_log.data()[j] < push.data()[1];
      for (int c = 0; c < 3; ++c) d->xfrc_applied[6 * torso + c] = on ? push.data()[2 + c] : 0.0;
    }
    const int bad = biped_pin::advance(m, d, substeps);
    for (long i = 0; i < nv; ++i) {
      const double a = left ? -d->qacc[nvroot + nv - 1 - i] : d->qacc[nvroot + i];
      QDD.data()[j * nv + i] = bad ? std::nan("") : a;
    }
    if (bad) return nb::make_tuple(j + 1, 3, j, bad, stand_force, Q, QD, QDD, QR, VV, B, F, C, Z);
    if (j + 1 == N || phase.data()[j + 1] != ph) progress(ph + 1, n_phase);
  }
  return nb::make_tuple(N, 0, -1, 0, stand_force, Q, QD, QDD, QR, VV, B, F, C, Z);
}

NB_MODULE(contactplanar, mod) {
  mod.doc() = "biped-pin's compiled MuJoCo contact plant for the thesis robot (its four laws, its motors)";
  mod.attr("PIN_VERSION") = BIPED_PIN_PIN_VERSION;
  mod.attr("MUJOCO_VERSION") = mjVERSION_HEADER;  // the headers built against (mujoco.mj_version() at run time)
  mod.def("simulate_contact_planar", &simulate_contact_planar,
          "The thesis robot's MuJoCo contact plant: its stand and walk under one of its four laws.");
}
