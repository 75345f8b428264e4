// biped-pin's compiled simulation loop: the welded plant's closed-loop RK4 of
// biped_pin/sim/welded.py::simulate (Fig. 4.2 of the thesis), tick for tick the
// same floating-point operations, on the pin wheel's libpinocchio (ABA, RNEA and
// the generalized gravity are its explicit instantiations, the ones the Python
// bindings call). biped_pin/sim/welded.py stays the reference; tests compare the two.
//
// Units: q [rad], qd [rad/s], qdd [rad/s^2], t [s], voltages [V] (torques [N m] for
// ideal actuators), forces [N], moments [N m], the ZMP [m].

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/vector.h>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/serialization.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "arrays.hpp"
#include "thesis_dynamics.hpp"
#include "welded_law.hpp"

namespace nb = nanobind;
using Vec = Eigen::VectorXd;
using biped_pin::In1;
using biped_pin::In2;
using Out2 = biped_pin::Out<double>;

namespace {

// A Pinocchio model, rebuilt from the text archive Python's Model.saveToString writes
// (every double round-trips exactly), with its Data.
struct Dynamics {
  pinocchio::Model model;
  pinocchio::Data data;
  explicit Dynamics(const std::string &archive) {
    model.loadFromString(archive);
    data = pinocchio::Data(model);
  }
  int nv() const { return model.nv; }
};

Eigen::Map<const Vec> vec(const In1 &a, long n, const char *name) {
  if (static_cast<long>(a.shape(0)) != n)
    throw std::invalid_argument(std::string(name) + ": expected " + std::to_string(n) + " values");
  return Eigen::Map<const Vec>(a.data(), n);
}

void check_rows(const In2 &a, size_t n, long nv, const char *name) {
  if (a.shape(0) != n || static_cast<long>(a.shape(1)) != nv)
    throw std::invalid_argument(std::string(name) + ": expected (" + std::to_string(n) + ", " + std::to_string(nv) +
                                ")");
}

using biped_pin::COMPUTED_TORQUE;

// simulate() of biped_pin/sim/welded.py with hold=True and integrator="rk4":
// the law once per period, its voltages held over the period, (4.14) integrated.
using Mat7 = Eigen::Matrix<double, 7, 7, Eigen::RowMajor>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

// The thesis robot's forward dynamics in closed form: (H(q) + diag(armature)) qdd = u - h(q, qd),
// H and h generated from the corrected section 2.5 (thesis_dynamics.hpp), solved by Cholesky.
Vec thesis_accel(const Vec &q, const Vec &qd, const Vec &u, const double *params, const Vec &armature) {
  Mat7 H;
  Vec7 h;
  biped_pin_native::thesis_dynamics(q.data(), qd.data(), params, H.data(), h.data());
  H.diagonal() += armature;
  return H.llt().solve(u - h);
}

Vec thesis_forward_dynamics(In1 q_, In1 qd_, In1 u_, In1 params_, In1 armature_) {
  if (static_cast<int>(params_.shape(0)) != biped_pin_native::THESIS_PARAMETERS)
    throw std::invalid_argument("params: expected " + std::to_string(biped_pin_native::THESIS_PARAMETERS) + " values");
  return thesis_accel(vec(q_, 7, "q"), vec(qd_, 7, "qd"), vec(u_, 7, "u"), params_.data(), vec(armature_, 7, "armature"));
}

// closed_form: the plant's dynamics from thesis_accel with these parameters instead of ABA
// (the caller has checked that they describe the same robot).
// law_closed_form: computed torque's H(q) y + h(q, qd) from the same closed form, the one
// evaluation the tick's first RK4 stage makes anyway (the caller has checked that the law's
// model is the plant's links).
nb::tuple simulate_welded(Dynamics &links, In1 armature_, bool closed_form, In1 params_, Dynamics &law_model, int law,
                          bool law_closed_form, In1 kp_, In1 kv_, In1 ki_, In1 damp_,
                          bool ideal, In1 rf_, In1 arm_, In1 inv_, In1 kbr_, In1 vmax_, bool limited, In1 gV_,
                          In1 drag_, In1 t_, In2 q_ref, In2 qd_ref, In2 qdd_ref, In1 q0_, In1 qd0_) {
  const long nv = links.model.nv;
  if (links.model.nq != nv || law_model.model.nv != nv)
    throw std::invalid_argument("the plant and the law need the same revolute joints (nq = nv)");
  // The plant: the links with the motors' reflected rotor inertia r^2 Jm as armature (4.14).
  pinocchio::Model plant = links.model;
  plant.armature = vec(armature_, nv, "armature");
  pinocchio::Data pdata(plant);
  if (closed_form && (nv != 7 || static_cast<int>(params_.shape(0)) != biped_pin_native::THESIS_PARAMETERS))
    throw std::invalid_argument("closed_form: the thesis robot's 7 joints and its parameters are expected");
  if (law_closed_form && !(closed_form && law == COMPUTED_TORQUE))
    throw std::invalid_argument("law_closed_form: computed torque on the closed form is expected");
  const double *params = params_.data();
  const Vec armature = plant.armature;
  const size_t n = t_.shape(0);
  if (n < 2) throw std::invalid_argument("the run needs at least two samples");
  check_rows(q_ref, n, nv, "q_ref");
  check_rows(qd_ref, n, nv, "qd_ref");
  check_rows(qdd_ref, n, nv, "qdd_ref");
  const Vec kp = vec(kp_, nv, "kp"), kv = vec(kv_, nv, "kv"), ki = vec(ki_, nv, "ki"), damp = vec(damp_, nv, "damping");
  const Vec rf = vec(rf_, nv, "rf"), arm = vec(arm_, nv, "armature"), inv = vec(inv_, nv, "inv");
  const Vec kbr = vec(kbr_, nv, "kbr"), vmax = vec(vmax_, nv, "v_max"), gV = vec(gV_, nv, "gV");
  const Vec drag = vec(drag_, nv, "drag");
  const double *t = t_.data();

  const size_t w = static_cast<size_t>(nv);
  Out2 Q = biped_pin::owned_array({n, w}), QD = biped_pin::owned_array({n, w});
  Out2 QDD = biped_pin::owned_array({n, w}), VV = biped_pin::owned_array({n, w});
  {
    nb::gil_scoped_release release;
    Vec q = vec(q0_, nv, "q0"), qd = vec(qd0_, nv, "qd0");
    Vec V(nv), u(nv);
    Mat7 H7;
    Vec7 h7;
    biped_pin::WeldedLaw wl(law, law_model.model, kp, kv, ki, damp, ideal, rf, arm, inv, kbr, vmax, limited);
    const double dt = t[1] - t[0];
    const double h = 0.5 * dt, s = dt / 6.0;

    auto accel = [&](const Vec &qq, const Vec &vv) -> Vec {
      u = gV.cwiseProduct(V) - drag.cwiseProduct(vv);  // (4.14): r Ka/Ra V - (back-EMF + friction) qd
      if (closed_form) return thesis_accel(qq, vv, u, params, armature);
      return pinocchio::aba(plant, pdata, qq, vv, u, pinocchio::Convention::LOCAL);
    };

    for (size_t k = 0; k < n; ++k) {
      Eigen::Map<const Vec> qr(q_ref.data() + k * nv, nv), vr(qd_ref.data() + k * nv, nv),
          ar(qdd_ref.data() + k * nv, nv);
      // The law, control/classical.py and control/computed_torque.py, then the motor inverse
      // (4.10) solved for V (sim/motor.py MotorBank.voltage) and the supply limit.
      if (law_closed_form) {  // (2.64) as H(q) y + h(q, qd), section 2.5's closed form
        wl.y = ar - kv.cwiseProduct(qd - vr) - kp.cwiseProduct(q - qr);  // (2.66)-(2.68)
        biped_pin_native::thesis_dynamics(q.data(), qd.data(), params, H7.data(), h7.data());
        wl.tau = H7 * wl.y + h7 + damp.cwiseProduct(qd);
      } else {
        wl.torque(t[k], q, qd, qr, vr, ar);
      }
      wl.voltage(qd);
      V = wl.V;
      Vec a1;
      if (law_closed_form) {  // the first stage at the tick's state: thesis_accel on the H, h just made
        u = gV.cwiseProduct(V) - drag.cwiseProduct(qd);
        H7.diagonal() += armature;
        a1 = H7.llt().solve(u - h7);
      } else {
        a1 = accel(q, qd);
      }
      Eigen::Map<Vec>(Q.data() + k * nv, nv) = q;
      Eigen::Map<Vec>(QD.data() + k * nv, nv) = qd;
      Eigen::Map<Vec>(QDD.data() + k * nv, nv) = a1;
      Eigen::Map<Vec>(VV.data() + k * nv, nv) = V;
      if (k == n - 1) break;
      // RK4 with the voltages held, in the reference's order of operations.
      const Vec q2 = q + h * qd, v2 = qd + h * a1;
      const Vec a2 = accel(q2, v2);
      const Vec q3 = q + h * v2, v3 = qd + h * a2;
      const Vec a3 = accel(q3, v3);
      const Vec q4 = q + dt * v3, v4 = qd + dt * a3;
      const Vec a4 = accel(q4, v4);
      const Vec dq = ((qd + 2.0 * v2) + 2.0 * v3) + v4;
      const Vec dv = ((a1 + 2.0 * a2) + 2.0 * a3) + a4;
      q = q + s * dq;
      qd = qd + s * dv;
    }
  }
  return nb::make_tuple(Q, QD, QDD, VV);
}

// ground_reaction() of biped_pin/sim/reaction.py for every sample: the ground's wrench
// on the welded stance foot about the sole origin, and the ZMP (3.1)-(3.5).
nb::tuple ground_reactions(Dynamics &links, In2 q_, In2 qd_, In2 qdd_) {
  const long nv = links.model.nv;
  const size_t n = q_.shape(0);
  check_rows(q_, n, nv, "q");
  check_rows(qd_, n, nv, "qd");
  check_rows(qdd_, n, nv, "qdd");
  Out2 F = biped_pin::owned_array({n, 3}), M = biped_pin::owned_array({n, 3}), Z = biped_pin::owned_array({n, 2});
  auto lifted_out = biped_pin::owned_array<bool>({n}, false);
  bool *lifted = lifted_out.data();
  {
    nb::gil_scoped_release release;
    const pinocchio::Inertia &foot = links.model.inertias[0];
    const Eigen::Vector3d weight = foot.mass() * links.model.gravity.linear();
    const Eigen::Vector3d c = foot.lever();
    const Eigen::Vector3d cw(c[1] * weight[2] - c[2] * weight[1], c[2] * weight[0] - c[0] * weight[2],
                             c[0] * weight[1] - c[1] * weight[0]);
    for (size_t k = 0; k < n; ++k) {
      Eigen::Map<const Vec> q(q_.data() + k * nv, nv), v(qd_.data() + k * nv, nv), a(qdd_.data() + k * nv, nv);
      pinocchio::rnea(links.model, links.data, q, v, a);
      const pinocchio::Force f1 = links.data.liMi[1].act(links.data.f[1]);  // foot on shin, stance frame
      const Eigen::Vector3d f = f1.linear() - weight, m = f1.angular() - cw;
      for (int i = 0; i < 3; ++i) {
        F.data()[3 * k + i] = f[i];
        M.data()[3 * k + i] = m[i];
      }
      lifted[k] = f[2] <= 0.0;
      Z.data()[2 * k] = lifted[k] ? 0.0 : -m[1] / f[2];
      Z.data()[2 * k + 1] = lifted[k] ? 0.0 : m[0] / f[2];
    }
  }
  return nb::make_tuple(F, M, Z, lifted_out);
}

// The whole-body CoM [m] (n, 3) and the world placements of the given frames (n, F x 16,
// each a row-major 4 x 4) over many configurations (any model, a floating base included):
// biped_pin/gait/record.py's per-sample centerOfMass + updateFramePlacement, in one call.
// A non-finite configuration gives NaN rows.
nb::tuple frame_kinematics(Dynamics &dyn, In2 Q_, const std::vector<long> &frames) {
  const long nq = dyn.model.nq;
  const size_t n = Q_.shape(0), F = frames.size();
  if (static_cast<long>(Q_.shape(1)) != nq) throw std::invalid_argument("Q: expected nq = " + std::to_string(nq) + " columns");
  for (long f : frames)
    if (f < 0 || f >= static_cast<long>(dyn.model.nframes)) throw std::invalid_argument("frame id out of range");
  Out2 com = biped_pin::owned_array({n, 3}), T = biped_pin::owned_array({n, 16 * F});
  {
    nb::gil_scoped_release release;
    const double nan = std::nan("");
    for (size_t k = 0; k < n; ++k) {
      Eigen::Map<const Vec> q(Q_.data() + k * nq, nq);
      if (!q.allFinite()) {
        for (int i = 0; i < 3; ++i) com.data()[3 * k + i] = nan;
        for (size_t i = 0; i < 16 * F; ++i) T.data()[16 * F * k + i] = nan;
        continue;
      }
      const Eigen::Vector3d c = pinocchio::centerOfMass(dyn.model, dyn.data, q, true);
      for (int i = 0; i < 3; ++i) com.data()[3 * k + i] = c[i];
      for (size_t j = 0; j < F; ++j) {
        const Eigen::Matrix4d M = pinocchio::updateFramePlacement(dyn.model, dyn.data, frames[j]).toHomogeneousMatrix();
        for (int r = 0; r < 4; ++r)
          for (int col = 0; col < 4; ++col) T.data()[16 * (F * k + j) + 4 * r + col] = M(r, col);
      }
    }
  }
  return nb::make_tuple(com, T);
}

// The welded log's world kinematics in one pass (biped_pin/gait/record.py's
// _welded_kinematics with model_landmarks and world_points, the same operations in the
// same order): per sample the model's frames and CoM by Pinocchio, the pelvis centre
// added, the stance foot's own mass put in, the model's points mapped to the world
// through the base placement B (y negated first where the model is mirrored), the
// landmarks put in their physical order, the swing sole's world placement. Frames:
// the ten landmark frames (frames[centre_index]'s point is moved by `centre` in its
// own axes) and then the swing sole. A non-finite configuration gives NaN rows.
using InB = nb::ndarray<const bool, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

nb::tuple welded_kinematics(Dynamics &dyn, In2 Q_, In2 B_, InB mirrored_, const std::vector<long> &frames,
                            long centre_index, In1 centre_, double base_mass, In1 base_lever_, double moving_mass,
                            const std::vector<long> &left_order) {
  const long nq = dyn.model.nq;
  const size_t n = Q_.shape(0);
  if (static_cast<long>(Q_.shape(1)) != nq) throw std::invalid_argument("Q: expected nq = " + std::to_string(nq) + " columns");
  if (B_.shape(0) != n || B_.shape(1) != 16) throw std::invalid_argument("B: expected (n, 16)");
  if (mirrored_.shape(0) != n) throw std::invalid_argument("mirrored: expected n values");
  if (frames.size() != 11 || left_order.size() != 10 || centre_index < 0 || centre_index >= 10)
    throw std::invalid_argument("expected ten landmark frames, the swing sole, and a 10-point order");
  for (long f : frames)
    if (f < 0 || f >= static_cast<long>(dyn.model.nframes)) throw std::invalid_argument("frame id out of range");
  for (long j : left_order)
    if (j < 0 || j >= 10) throw std::invalid_argument("left_order: indices 0..9 expected");
  const Eigen::Vector3d centre = vec(centre_, 3, "centre"), lever = vec(base_lever_, 3, "base_lever");
  Out2 com = biped_pin::owned_array({n, 3});
  auto lms = biped_pin::owned_array<double>({n, 10, 3}), soles = biped_pin::owned_array<double>({n, 2, 4, 4});
  {
    nb::gil_scoped_release release;
    const double nan = std::nan("");
    const double *Bs = B_.data();
    const bool *mir = mirrored_.data();
    const Eigen::Vector3d wl = base_mass * lever;  // numpy's base.mass * base.lever
    const double total = moving_mass + base_mass;
    double pts[11][3], rot[3][3], world[10][3], c[3];
    for (size_t k = 0; k < n; ++k) {
      const double *B = Bs + 16 * k;
      const bool m = mir[k];
      const double sy = m ? -1.0 : 1.0;
      // (R p + t) of plant.py's world_points, its order: ((p0 R_r0 + p1 R_r1) + p2 R_r2) + t_r.
      auto to_world = [&](const double *p, double *out) {
        const double p0 = p[0], p1 = p[1] * sy, p2 = p[2];
        for (int r = 0; r < 3; ++r) out[r] = ((p0 * B[4 * r] + p1 * B[4 * r + 1]) + p2 * B[4 * r + 2]) + B[4 * r + 3];
      };
      Eigen::Map<const Vec> q(Q_.data() + k * nq, nq);
      double *L = lms.data() + 30 * k, *S = soles.data() + 32 * k;
      double *near = S + (m ? 16 : 0), *swing = S + (m ? 0 : 16);
      for (int i = 0; i < 16; ++i) near[i] = B[i];
      for (int i = 0; i < 16; ++i) swing[i] = (i == 15) ? 1.0 : (i >= 12 ? 0.0 : nan);
      if (!q.allFinite()) {
        for (int i = 0; i < 3; ++i) com.data()[3 * k + i] = nan;
        for (int i = 0; i < 30; ++i) L[i] = nan;
        continue;
      }
      const Eigen::Vector3d cm = pinocchio::centerOfMass(dyn.model, dyn.data, q, true);
      for (size_t j = 0; j < 11; ++j) {
        const pinocchio::SE3 &M = pinocchio::updateFramePlacement(dyn.model, dyn.data, frames[j]);
        for (int i = 0; i < 3; ++i) pts[j][i] = M.translation()[i];
        if (j == static_cast<size_t>(centre_index)) {  // the pelvis centre: p + ((R_i0 c0 + R_i1 c1) + R_i2 c2)
          const Eigen::Matrix3d &R = M.rotation();
          for (int i = 0; i < 3; ++i)
            pts[j][i] = pts[j][i] + ((R(i, 0) * centre[0] + R(i, 1) * centre[1]) + R(i, 2) * centre[2]);
        }
        if (j == 10) {  // the swing sole's rotation, M R M in left stance (M = diag(1, -1, 1))
          const Eigen::Matrix3d &R = M.rotation();
          const double s[3] = {1.0, sy, 1.0};
          for (int r = 0; r < 3; ++r)
            for (int col = 0; col < 3; ++col) rot[r][col] = m ? R(r, col) * (s[r] * s[col]) : R(r, col);
        }
      }
      for (int i = 0; i < 3; ++i) c[i] = (cm[i] * moving_mass + wl[i]) / total;
      to_world(c, com.data() + 3 * k);
      for (int j = 0; j < 10; ++j) to_world(pts[j], world[j]);
      for (int j = 0; j < 10; ++j) {
        const int src = m ? static_cast<int>(left_order[j]) : j;
        for (int i = 0; i < 3; ++i) L[3 * j + i] = world[src][i];
      }
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col)
          swing[4 * r + col] = (B[4 * r] * rot[0][col] + B[4 * r + 1] * rot[1][col]) + B[4 * r + 2] * rot[2][col];
      double sp[3];
      to_world(pts[9], sp);
      for (int r = 0; r < 3; ++r) swing[4 * r + 3] = sp[r];
    }
  }
  return nb::make_tuple(com, lms, soles);
}

}  // namespace

NB_MODULE(welded, m) {
  m.doc() = "biped-pin's compiled welded-plant loop on libpinocchio";
  m.attr("PIN_VERSION") = BIPED_PIN_PIN_VERSION;
  nb::class_<Dynamics>(m, "Dynamics")
      .def(nb::init<const std::string &>(), nb::arg("archive"), "A model from Model.saveToString()'s text archive.")
      .def_prop_ro("nv", &Dynamics::nv);
  m.def("simulate_welded", &simulate_welded, "The welded plant's closed loop, RK4 with held voltages.");
  m.def("thesis_forward_dynamics", &thesis_forward_dynamics, nb::arg("q"), nb::arg("qd"), nb::arg("u"),
        nb::arg("params"), nb::arg("armature"), "qdd of the thesis robot in closed form (corrected section 2.5).");
  m.def("frame_kinematics", &frame_kinematics, nb::arg("dynamics"), nb::arg("Q"), nb::arg("frames"),
        "CoM and frame placements over many configurations.");
  m.def("welded_kinematics", &welded_kinematics, "The welded log's world CoM, landmarks and soles per sample.");
  m.def("ground_reactions", &ground_reactions, "The stance foot's ground wrench and ZMP per sample.");
}
