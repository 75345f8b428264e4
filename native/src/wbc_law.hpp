// biped-pin's whole-body QP with the DCM stabiliser, compiled: the law of
// biped_pin/control/balance.py::BalancedWholeBody (its contact transitions, the DCM
// stabiliser of biped_pin/control/dcm.py, the step adjuster of
// biped_pin/control/step_adjust.py) on the QP of wbc_qp.hpp. The same Pinocchio calls in
// the same order; the Python law stays the reference and supplies every constant
// (biped_pin/sim/native_contact.py).
//
// Units: q [rad or m], v [rad/s or m/s], accelerations [rad/s^2 or m/s^2], t [s],
// tau [N m], forces [N], moments [N m], lengths [m].
#pragma once

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/spatial/explog.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "wbc_qp.hpp"

namespace biped_pin {

class WbcLaw {
 public:
  WbcLaw(const pinocchio::Model &model, WbcParams p) : m_(model), p_(std::move(p)), d_(model), dr_(model), qd_(model) {
    touched_[0] = touched_[1] = -std::numeric_limits<double>::infinity();
  }

  int failures() const { return failures_; }

  // BalancedWholeBody.torque: the actuated torques with the soles of mask `planned` on the
  // floor by the plan; `clock` (now, phase start, phase end) [s] or null; `lifting` the sole
  // (0 right, 1 left, -1 none) that leaves at the end of the current double support.
  Vec torque(const Vec &q, const Vec &v, const Vec &qr, const Vec &vr, const Vec &ar, int planned,
             const double *clock, int lifting) {
    const long nv = m_.nv;
    pinocchio::centerOfMass(m_, dr_, qr, vr, ar);
    Eigen::Vector3d c_ref = dr_.com[0], cd_ref = dr_.vcom[0], cdd_ref = dr_.acom[0];
    pinocchio::updateFramePlacements(m_, dr_);
    pinocchio::centerOfMass(m_, d_, q, v);
    const Eigen::Vector3d c = d_.com[0], cd = d_.vcom[0];
    int on = 0, late = 0;
    std::vector<std::pair<int, double>> fmax;
    contacts(planned, clock, lifting, on, late, fmax);
    int free_side = -1;
    for (int s = 0; s < 2 && free_side < 0; ++s)
      if (!(on & mask(s))) free_side = s;
    if (p_.adjust && free_side < 0 && landing_side_ >= 0) {  // touchdown: the plan follows the sole
      touchdown(landing_side_, landing_);
      landing_side_ = -1;
    }
    if (p_.adjust) c_ref.head<2>() += offset_;
    const Eigen::Vector3d com_acc = com_acceleration(c, cd, c_ref, cd_ref, cdd_ref);
    Swing swing;
    if (free_side >= 0) {
      const int fid = p_.fid[free_side];
      swing.side = free_side;
      swing.pose = dr_.oMf[fid];
      swing.velocity = pinocchio::getFrameVelocity(m_, dr_, fid, pinocchio::LOCAL_WORLD_ALIGNED).toVector();
      swing.acceleration =
          pinocchio::getFrameClassicalAcceleration(m_, dr_, fid, pinocchio::LOCAL_WORLD_ALIGNED).toVector();
      if (late & mask(free_side)) {  // down onto the floor where it was to land
        swing.velocity.setZero();
        swing.acceleration.setZero();
        swing.velocity[2] = -p_.landing_speed;
        if (p_.adjust && landing_side_ >= 0) swing.pose.translation().head<2>() += shift(free_side, landing_, 1.0, 1.0)[0];
      } else if (p_.adjust && clock) {
        const double now = clock[0], t0 = clock[1], t1 = clock[2], s = (now - t0) / (t1 - t0);
        const Eigen::Vector2d error = dcm(c, cd) - dcm(c_ref, cd_ref);
        recover(free_side, error);
        if (landing_side_ < 0 || s < p_.landing_freeze) {
          landing_side_ = free_side;
          landing_ = landing(error, t1 - now, free_side);
        }
        const auto sh = shift(free_side, landing_, s, t1 - t0);
        swing.pose.translation().head<2>() += sh[0];
        swing.velocity.head<2>() += sh[1];
        swing.acceleration.head<2>() += sh[2];
      }
    }
    const Eigen::Matrix3d R_ref = Eigen::Quaterniond(qr[6], qr[3], qr[4], qr[5]).normalized().toRotationMatrix();
    const Eigen::Matrix3d R = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix();
    const Eigen::Vector3d base_acc = R_ref * ar.segment<3>(3) +
                                     p_.kv_base * (R_ref * vr.segment<3>(3) - R * v.segment<3>(3)) +
                                     p_.kp_base * pinocchio::log3(Eigen::Matrix3d(R_ref * R.transpose()));
    const long n_act = nv - 6;
    const Vec posture = ar.tail(n_act) + p_.kv_posture * (vr.tail(n_act) - v.tail(n_act)) +
                        p_.kp_posture * pinocchio::difference(m_, q, qr).tail(n_act);
    return solve_qp(m_, qd_, p_, failures_, q, v, com_acc, free_side >= 0 ? &swing : nullptr, base_acc, posture, on,
                    fmax, recovering_);
  }

 private:
  static int mask(int side) { return sole_mask(side); }

  // BalancedWholeBody._lowest: the height above the floor [m] of the sole's lowest corner
  // (d_ holds its frame's placement).
  double lowest(int side) const {
    const pinocchio::SE3 &M = d_.oMf[p_.fid[side]];
    const Mat &c = p_.corners[side];
    double low = std::numeric_limits<double>::infinity();
    for (long k = 0; k < c.rows(); ++k)
      low = std::min(low, M.translation()[2] + M.rotation()(2, 0) * c(k, 0) + M.rotation()(2, 1) * c(k, 1));
    return low;
  }

  // BalancedWholeBody._contacts: the soles on the floor (mask `on`), the planned ones still
  // above it (`late`) and the ramps' normal-force bounds [N] in the order the Python dict has.
  void contacts(int planned, const double *clock, int lifting, int &on, int &late,
                std::vector<std::pair<int, double>> &fmax) {
    const double inf = std::numeric_limits<double>::infinity();
    for (int side = 0; side < 2; ++side) {
      if (!(planned & mask(side))) {
        touched_[side] = inf;  // in the air
        continue;
      }
      if (touched_[side] == inf) {  // the plan has landed it: is it on the floor?
        const int fid = p_.fid[side];
        pinocchio::updateFramePlacement(m_, d_, fid);
        const double waited = clock ? clock[0] - clock[1] : inf;  // no clock: no wait
        if (lowest(side) > p_.touch_height && waited < p_.late_limit) {
          late |= mask(side);
          continue;
        }
        touched_[side] = clock ? clock[0] : -inf;
      }
      on |= mask(side);
      if (clock && clock[0] - touched_[side] < p_.force_ramp)
        fmax.emplace_back(side, p_.weight * std::max(clock[0] - touched_[side], 0.0) / p_.force_ramp);
    }
    if (clock && on == (RIGHT_SOLE | LEFT_SOLE) && lifting >= 0) {
      const double remaining = clock[2] - clock[0];  // [s] to the planned lift-off
      if (remaining < p_.force_ramp) {
        const double bound = p_.weight * std::max(remaining, 0.0) / p_.force_ramp;
        auto it = std::find_if(fmax.begin(), fmax.end(), [&](const auto &e) { return e.first == lifting; });
        if (it == fmax.end())
          fmax.emplace_back(lifting, bound);
        else
          it->second = std::min(it->second, bound);
      }
    }
  }

  // DcmStabiliser
  Eigen::Vector2d dcm(const Eigen::Vector3d &c, const Eigen::Vector3d &cd) const {
    return c.head<2>() + cd.head<2>() / p_.omega;
  }
  Eigen::Vector3d com_acceleration(const Eigen::Vector3d &c, const Eigen::Vector3d &cd, const Eigen::Vector3d &c_ref,
                                   const Eigen::Vector3d &cd_ref, const Eigen::Vector3d &cdd_ref) const {
    const double w2 = p_.omega * p_.omega;
    const Eigen::Vector2d p_ref = c_ref.head<2>() - cdd_ref.head<2>() / w2;
    const Eigen::Vector2d zmp = p_ref + (1.0 + p_.k_dcm / p_.omega) * (dcm(c, cd) - dcm(c_ref, cd_ref));
    Eigen::Vector3d out;
    out.head<2>() = w2 * (c.head<2>() - zmp);
    out[2] = cdd_ref[2] + p_.kv_z * (cd_ref[2] - cd[2]) + p_.kp_z * (c_ref[2] - c[2]);
    return out;
  }

  // BalancedWholeBody._recover: the recovery begins at a DCM error towards the stance sole's
  // outside past recovery_error [m] and goes on into the next single support while the
  // error is past it there, either way.
  void recover(int swing, const Eigen::Vector2d &error) {
    const bool large = std::abs(error[1]) > p_.recovery_error;
    const double outside = swing == 1 ? -1.0 : 1.0;  // the stance sole's outside: the right's is -y
    if (swing != recovery_swing_) recovering_ = recovering_ && large;  // a new single support
    if (error[1] * outside > p_.recovery_error) recovering_ = true;
    recovery_swing_ = swing;
  }

  // StepAdjuster
  Eigen::Vector2d landing(const Eigen::Vector2d &e, double remaining, int swing) const {
    const double grow = std::expm1(p_.omega * std::max(remaining, 0.0));
    Eigen::Vector2d d;
    for (int j = 0; j < 2; ++j) {
      const double held = std::min(std::max(e[j], -p_.room[j]), p_.room[j]);
      d[j] = std::min(std::max(e[j] + grow * (e[j] - held), -p_.reach[j]), p_.reach[j]);
    }
    const double outward = swing == 1 ? 1.0 : -1.0;  // the left sole's outside is +y
    if (d[1] * outward < -p_.inward) d[1] = -p_.inward * outward;
    return d;
  }
  std::array<Eigen::Vector2d, 3> shift(int swing, const Eigen::Vector2d &adjust, double s, double duration) const {
    s = std::min(std::max(s, 0.0), 1.0);
    const double b = s * s * s * (10 - 15 * s + 6 * s * s), db = 30 * s * s * (1 - s) * (1 - s),
                 ddb = 60 * s * (1 - s) * (1 - 2 * s);  // the quintic blend and its derivatives in s
    const Eigen::Vector2d span = offset_ + adjust - placed_[swing];
    return {placed_[swing] + b * span, db / duration * span, ddb / (duration * duration) * span};
  }
  void touchdown(int swing, const Eigen::Vector2d &adjust) {
    offset_ += adjust;
    placed_[swing] = offset_;
  }

  const pinocchio::Model &m_;
  WbcParams p_;
  pinocchio::Data d_, dr_, qd_;  // the measured state's, the reference's, the QP's
  double touched_[2];            // when each sole on the floor touched it [s]; inf: in the air
  int landing_side_ = -1;        // the swing sole of the last landing adjustment (-1: none)
  Eigen::Vector2d landing_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d offset_ = Eigen::Vector2d::Zero(), placed_[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  int failures_ = 0;
  bool recovering_ = false;  // the recovery of balance.py's RECOVERY_ERROR
  int recovery_swing_ = -1;  // the swing sole of the last single-support tick (-1: none yet)
};

}  // namespace biped_pin
