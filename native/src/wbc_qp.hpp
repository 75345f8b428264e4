// The whole-body QP of biped_pin/control/task_qp.py::WholeBodyQP, compiled: the same tasks,
// equalities and inequalities in the same order, solved by the DAQP release the Python
// reference calls through qpsolvers (daqp_solve.hpp). Every constant comes from the Python
// law (WbcParams, filled by biped_pin/sim/native_contact.py).
//
// Units: q [rad or m], v [rad/s or m/s], accelerations [rad/s^2 or m/s^2], tau [N m],
// forces [N], moments [N m], lengths [m].
#pragma once

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/spatial/explog.hpp>

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "daqp_solve.hpp"

namespace biped_pin {

constexpr int RIGHT_SOLE = 1, LEFT_SOLE = 2;  // sole masks: bit 1 the right sole, bit 2 the left

// Every constant of the law, read off the Python law by biped_pin/sim/native_contact.py.
struct WbcParams {
  // TaskWeights (task_qp.py)
  double w_com, w_swing, w_base, w_posture, w_momentum, w_force, w_acc, w_com_recovery;
  double kp_swing, kv_swing, kp_base, kv_base, kp_posture, kv_posture, kv_contact, kv_momentum;
  int fid[2];               // the right and left sole frames
  double mass, weight;      // [kg], [N]
  Vec effort, speed;        // [N m], [rad/s] (inf: no limit), actuated joints
  Vec pos_lo, pos_hi;       // [rad] (-inf / inf: no limit)
  double headroom, speed_horizon, no_bound;
  Mat sole_G[3];            // the soles' cone and CoP rows on x = (a, lambda) for masks 1, 2, 3
  Vec sole_h[3];
  Mat recovery_G[3];        // the same with the recovery's rectangles (task_qp.RECOVERY_MARGIN)
  Vec recovery_h[3];
  Vec force_w[2];           // the wrench regularisation's weights for one and two soles
  // DcmStabiliser (dcm.py)
  double omega, k_dcm, kp_z, kv_z;
  // StepAdjuster (step_adjust.py); adjust false: no adjuster (k_dcm = 0)
  bool adjust;
  double room[2], reach[2], inward;
  // contact transitions (balance.py)
  double touch_height, landing_speed, late_limit, force_ramp, landing_freeze, recovery_error;
  Mat corners[2];           // each sole's polygon in its own frame (K, 2) [m], right then left
};

// The swing sole's planned motion (world-aligned at the sole, linear then angular).
struct Swing {
  int side = -1;
  pinocchio::SE3 pose;
  Eigen::Matrix<double, 6, 1> velocity, acceleration;
};

inline int sole_mask(int side) { return side == 0 ? RIGHT_SOLE : LEFT_SOLE; }

// WholeBodyQP.solve: the torques [N m] of the tick's QP at state (q, v), the soles of mask
// `sides` on the floor, `fmax` the ramps' normal-force bounds [N] (side, bound) in order; `d`
// the QP's own Pinocchio data; `failures` counts the ticks whose torque bounds could not be met.
inline Vec solve_qp(const pinocchio::Model &m, pinocchio::Data &d, const WbcParams &p, int &failures, const Vec &q,
                    const Vec &v, const Eigen::Vector3d &com_acc, const Swing *swing, const Eigen::Vector3d &base_acc,
                    const Vec &posture_acc, int sides, const std::vector<std::pair<int, double>> &fmax,
                    bool recovering) {
  using pinocchio::LOCAL;
  using pinocchio::LOCAL_WORLD_ALIGNED;
  const long nv = m.nv, n_act = nv - 6;
  std::vector<int> order;  // the stance soles, right then left
  for (int s = 0; s < 2; ++s)
    if (sides & sole_mask(s)) order.push_back(s);
  const long k = static_cast<long>(order.size()), n = nv + 6 * k;
  const Vec zero = Vec::Zero(nv);
  pinocchio::forwardKinematics(m, d, q, v, zero);
  pinocchio::computeJointJacobians(m, d, q);
  pinocchio::updateFramePlacements(m, d);
  pinocchio::crba(m, d, q);
  Mat M = d.M;
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
  const Vec h = pinocchio::nonLinearEffects(m, d, q, v);
  std::vector<Mat> Jc;
  std::vector<Eigen::Matrix<double, 6, 1>> drift_c, vel_c;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J6(6, nv);
  for (int s : order) {
    J6.setZero();
    pinocchio::getFrameJacobian(m, d, p.fid[s], LOCAL, J6);
    Jc.emplace_back(J6);
    drift_c.push_back(pinocchio::getFrameAcceleration(m, d, p.fid[s], LOCAL).toVector());
    vel_c.push_back(pinocchio::getFrameVelocity(m, d, p.fid[s], LOCAL).toVector());
  }
  const Mat dAg = pinocchio::computeCentroidalMapTimeVariation(m, d, q, v);  // returns dA_g; d.Ag is A_g
  const Mat Ag = d.Ag;  // its linear rows are m J_com: m c'' = (A_g a + dA_g v) linear
  const Mat Jcom = Ag.topRows(3) / p.mass;
  const Vec com_drift = dAg.topRows(3) * v / p.mass;
  Mat P = Mat::Zero(n, n);
  Vec r = Vec::Zero(n);
  auto task = [&](const Mat &J, const Vec &target, double weight) {
    const Mat WJt = weight * J.transpose();
    P.topLeftCorner(nv, nv) += WJt * J;
    r.head(nv) -= WJt * target;
  };
  task(Jcom, com_acc - com_drift, recovering ? p.w_com_recovery : p.w_com);
  if (swing) {
    const int fid = p.fid[swing->side];
    J6.setZero();
    pinocchio::getFrameJacobian(m, d, fid, LOCAL_WORLD_ALIGNED, J6);
    const Eigen::Matrix<double, 6, 1> drift =
        pinocchio::getFrameClassicalAcceleration(m, d, fid, LOCAL_WORLD_ALIGNED).toVector();
    const pinocchio::SE3 &cur = d.oMf[fid];
    Eigen::Matrix<double, 6, 1> err;
    err.head<3>() = swing->pose.translation() - cur.translation();
    err.tail<3>() = pinocchio::log3(Eigen::Matrix3d(swing->pose.rotation() * cur.rotation().transpose()));
    const Eigen::Matrix<double, 6, 1> vel = pinocchio::getFrameVelocity(m, d, fid, LOCAL_WORLD_ALIGNED).toVector();
    const Eigen::Matrix<double, 6, 1> target =
        swing->acceleration + p.kv_swing * (swing->velocity - vel) + p.kp_swing * err;
    task(Mat(J6), Vec(target - drift), p.w_swing);
  }
  Mat Jb6 = Mat::Zero(6, nv);
  {
    Eigen::Matrix<double, 6, Eigen::Dynamic> Jj = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, nv);
    pinocchio::getJointJacobian(m, d, 1, LOCAL_WORLD_ALIGNED, Jj);  // the free flyer
    Jb6 = Jj;
  }
  task(Mat(Jb6.bottomRows(3)), Vec(base_acc), p.w_base);  // a free flyer's angular acceleration has no drift
  if (p.w_momentum > 0) {
    const Mat Ag_ang = Ag.bottomRows(3) / p.mass;
    const Vec L = Ag_ang * v;
    task(Ag_ang, Vec(-p.kv_momentum * L - dAg.bottomRows(3) * v / p.mass), p.w_momentum);
  }
  P.block(6, 6, n_act, n_act).diagonal().array() += p.w_posture;
  r.segment(6, n_act) -= p.w_posture * posture_acc;
  P.topLeftCorner(nv, nv).diagonal().array() += p.w_acc;
  if (k) P.bottomRightCorner(6 * k, 6 * k).diagonal() += p.w_force * p.force_w[k - 1];
  // Equalities: the base rows of the dynamics, then each stance sole's acceleration.
  Mat JcT = Mat::Zero(nv, 6 * k);
  for (long i = 0; i < k; ++i) JcT.middleCols(6 * i, 6) = Jc[i].transpose();
  Mat A = Mat::Zero(6 + 6 * k, n);
  Vec b(6 + 6 * k);
  A.block(0, 0, 6, nv) = M.topRows(6);
  A.block(0, nv, 6, 6 * k) = -JcT.topRows(6);
  b.head(6) = -h.head(6);
  for (long i = 0; i < k; ++i) {
    A.block(6 + 6 * i, 0, 6, nv) = Jc[i];
    b.segment(6 + 6 * i, 6) = -drift_c[i] - p.kv_contact * vel_c[i];
  }
  // Inequalities in DAQP's layout: the joints' speed and position limits as simple bounds on
  // a, then the soles' cones and CoPs (and the ramps' f_z bounds), then each torque between
  // its two bounds; then the equalities.
  const double NB = p.no_bound;
  Vec lo = Vec::Constant(nv, -NB), hi = Vec::Constant(nv, NB);
  for (long j = 0; j < n_act; ++j)
    if (std::isfinite(p.speed[j])) {  // |v + a T| <= top
      const double top = p.headroom * p.speed[j];
      hi[6 + j] = (top - v[6 + j]) / p.speed_horizon;
      lo[6 + j] = (-top - v[6 + j]) / p.speed_horizon;
    }
  const double T2 = 0.5 * p.speed_horizon * p.speed_horizon;
  for (long j = 0; j < n_act; ++j) {
    const double ahead = q[7 + j] + p.speed_horizon * v[6 + j];  // where the joint goes at its speed [rad]
    if (std::isfinite(p.pos_hi[j])) hi[6 + j] = std::min(hi[6 + j], (p.pos_hi[j] - ahead) / T2);
    if (std::isfinite(p.pos_lo[j])) lo[6 + j] = std::max(lo[6 + j], (p.pos_lo[j] - ahead) / T2);
  }
  const Mat *sole_G = recovering ? p.recovery_G : p.sole_G;
  const Vec *sole_h = recovering ? p.recovery_h : p.sole_h;
  const long n_sole = k ? sole_G[sides - 1].rows() + static_cast<long>(fmax.size()) : 0;
  const long n_eq = A.rows(), n_rows = n_sole + n_act + n_eq;
  Mat C = Mat::Zero(n_rows, n);
  Vec upper(n_rows), lower = Vec::Constant(n_rows, -NB);
  std::vector<int> sense(n_rows, 0);
  if (k) {
    const long r0 = sole_G[sides - 1].rows();
    C.topRows(r0) = sole_G[sides - 1];
    upper.head(r0) = sole_h[sides - 1];
    for (size_t i = 0; i < fmax.size(); ++i) {  // f_z <= fmax, the normal force of the LOCAL wrench
      const long at = std::find(order.begin(), order.end(), fmax[i].first) - order.begin();
      C(r0 + i, nv + 6 * at + 2) = 1.0;
      upper[r0 + i] = fmax[i].second;
    }
  }
  C.block(n_sole, 0, n_act, nv) = M.bottomRows(n_act);
  C.block(n_sole, nv, n_act, 6 * k) = -JcT.bottomRows(n_act);
  const Vec bound = p.headroom * p.effort;
  upper.segment(n_sole, n_act) = bound - h.tail(n_act);
  lower.segment(n_sole, n_act) = -bound - h.tail(n_act);
  C.bottomRows(n_eq) = A;
  upper.tail(n_eq) = b;
  for (long i = n_sole + n_act; i < n_rows; ++i) sense[i] = 5;  // equality rows, as qpsolvers sets them
  Vec x;
  bool ok = false;
  if ((lo.array() <= hi.array()).all()) {  // else no acceleration meets the joints' limits
    Vec up_all(nv + n_rows), low_all(nv + n_rows);
    up_all << hi, upper;
    low_all << lo, lower;
    std::vector<int> sense_all(nv, 0);
    sense_all.insert(sense_all.end(), sense.begin(), sense.end());
    ok = daqp_general(P, r, static_cast<int>(nv), C, up_all, low_all, sense_all, x);
  }
  if (!ok) {  // the limits cannot all be met: the cones and CoPs kept, the torques clipped after
    ++failures;
    Mat C2(n_sole + n_eq, n);
    C2 << C.topRows(n_sole), A;
    Vec up2(n_sole + n_eq), low2 = Vec::Constant(n_sole + n_eq, -NB);
    up2 << upper.head(n_sole), b;
    std::vector<int> sense2(n_sole + n_eq, 0);
    for (long i = n_sole; i < n_sole + n_eq; ++i) sense2[i] = 5;
    if (!daqp_general(P, r, 0, C2, up2, low2, sense2, x)) {  // nor the cones: the equalities and tasks by least squares
      Mat AP(A.rows() + n, n);
      AP << A, P;
      Vec br(A.rows() + n);
      br << b, -r;
      x = Eigen::CompleteOrthogonalDecomposition<Mat>(AP).solve(br);
    }
  }
  const Vec tau = M.bottomRows(n_act) * x.head(nv) + h.tail(n_act) - JcT.bottomRows(n_act) * x.tail(6 * k);
  return tau.cwiseMax(-p.effort).cwiseMin(p.effort);
}

}  // namespace biped_pin
