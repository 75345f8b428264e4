// The thesis's four tracking laws and the motor inverse, as control/classical.py,
// control/computed_torque.py and sim/motor.py compute them: the same floating-point
// operations in the same order (the welded loop and the thesis robot's contact loop
// both call this; their Python references are the tests' yardstick).
//
// Units: q [rad], qd [rad/s], qdd [rad/s^2], t [s], torques [N m], voltages [V]
// (torques [N m] for ideal actuators).
#pragma once

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace biped_pin {

enum Law { PD = 0, PD_GRAVITY = 1, PID = 2, COMPUTED_TORQUE = 3 };

struct WeldedLaw {
  using Vec = Eigen::VectorXd;
  int law;
  const pinocchio::Model &model;  // the law's model (PD + gravity and computed torque)
  pinocchio::Data data;
  Vec kp, kv, ki, damp;                // gains [per law's units], joint damping [N m s/rad]
  bool ideal, limited;                 // ideal actuators (V = tau); the supply bounds V
  Vec rf, arm, inv, kbr, vmax;         // the motor inverse (4.10)'s coefficients, the supply [V]
  Vec integral, y, tau, em, V;
  bool have_prev = false;
  double t_prev = 0.0;

  WeldedLaw(int law_, const pinocchio::Model &m, const Vec &kp_, const Vec &kv_, const Vec &ki_, const Vec &damp_,
            bool ideal_, const Vec &rf_, const Vec &arm_, const Vec &inv_, const Vec &kbr_, const Vec &vmax_,
            bool limited_)
      : law(law_), model(m), data(m), kp(kp_), kv(kv_), ki(ki_), damp(damp_), ideal(ideal_), limited(limited_),
        rf(rf_), arm(arm_), inv(inv_), kbr(kbr_), vmax(vmax_), integral(Vec::Zero(m.nv)), y(m.nv), tau(m.nv),
        em(m.nv), V(m.nv) {}

  void reset() {  // Controller.reset(): the PID's integral and clock
    integral.setZero();
    have_prev = false;
    t_prev = 0.0;
  }

  // The law's torque [N m] at (q, qd) for the reference (qr, vr, ar) at time t [s] into `tau`.
  // Computed torque's acceleration command stays in `y` (the motor inverse reads it).
  template <typename A, typename B, typename C, typename D, typename E>
  void torque(double t, const A &q, const B &qd, const C &qr, const D &vr, const E &ar) {
    if (law == COMPUTED_TORQUE) {
      y = ar - kv.cwiseProduct(qd - vr) - kp.cwiseProduct(q - qr);  // (2.66)-(2.68)
      tau = pinocchio::rnea(model, data, q, qd, y) + damp.cwiseProduct(qd);  // (2.64)
      return;
    }
    tau = (-kv).cwiseProduct(qd - vr) - kp.cwiseProduct(q - qr);  // (2.71)
    if (law == PD_GRAVITY) tau = tau + pinocchio::computeGeneralizedGravity(model, data, q);  // (2.75)
    if (law == PID) {  // (2.76), the integral by the rectangle rule
      if (have_prev) integral = integral + (q - qr) * (t - t_prev);
      tau = tau - ki.cwiseProduct(integral);
    }
    have_prev = true;
    t_prev = t;
  }

  // The motor inverse (4.10) solved for the voltages [V] of `tau` at qd (MotorBank.voltage),
  // then the supply limit, into `V`.
  template <typename B>
  void voltage(const B &qd) {
    if (ideal) {
      V = tau;
      return;
    }
    em = tau + rf.cwiseProduct(qd);
    if (law == COMPUTED_TORQUE) em = em + arm.cwiseProduct(y);
    V = inv.cwiseProduct(em) + kbr.cwiseProduct(qd);
    if (limited) V = V.cwiseMax(-vmax).cwiseMin(vmax);
  }
};

}  // namespace biped_pin
