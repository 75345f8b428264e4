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
  double w_com, w_swing, w_base, w_posture, w_momentum, w_force, w_acc;
  double kp_swing, kv_swing, kp_base, kv_base, kp_posture, kv_posture, kv_contact, kv_momentum;
  int fid[2];               // the right and left sole frames
  double mass, weight;      // [kg], [N]
  Vec effort, speed;        // [N m], [rad/s] (inf: no limit), actuated joints
  Vec pos_lo, pos_hi;       // [rad] (-inf / inf: no limit)
  double headroom, speed_horizon;
  Mat sole_G[3];            // the soles' cone and CoP rows on x = (a, lambda) for masks 1, 2, 3
  Vec sole_h[3];
  Vec force_w[2];           // the wrench regularisation's weights for one and two soles
  // DcmStabiliser (dcm.py)
  double omega, k_dcm, kp_z, kv_z;
  // StepAdjuster (step_adjust.py); adjust false: no adjuster (k_dcm = 0)
  bool adjust;
  double room[2], reach[2], inward;
  // contact transitions (balance.py)
  double touch_height, landing_speed, late_limit, force_ramp, landing_freeze;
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
                    const Vec &posture_acc, int sides, const std::vector<std::pair<int, double>> &fmax) {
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
  pinocchio::centerOfMass(m, d, q, v, zero);
  const Eigen::Vector3d com_drift = d.acom[0];
  const Mat Jcom = pinocchio::jacobianCenterOfMass(m, d, q, false);
  Mat P = Mat::Zero(n, n);
  Vec r = Vec::Zero(n);
  auto task = [&](const Mat &J, const Vec &target, double weight) {
    const Mat WJt = weight * J.transpose();
    P.topLeftCorner(nv, nv) += WJt * J;
    r.head(nv) -= WJt * target;
  };
  task(Jcom, com_acc - com_drift, p.w_com);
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
    const Mat dAg = pinocchio::computeCentroidalMapTimeVariation(m, d, q, v);
    const Mat Ag = Mat(d.Ag).bottomRows(3) / p.mass;
    const Vec L = Ag * v;
    task(Ag, Vec(-p.kv_momentum * L - dAg.bottomRows(3) * v / p.mass), p.w_momentum);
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
  // Inequalities: the soles' cones and CoPs (and the ramps' f_z bounds), the torques,
  // the speeds, the positions.
  std::vector<Mat> Gr;
  std::vector<Vec> hr;
  if (k) {
    Mat Gs = p.sole_G[sides - 1];
    Vec hs = p.sole_h[sides - 1];
    if (!fmax.empty()) {
      const long r0 = Gs.rows();
      Gs.conservativeResize(r0 + static_cast<long>(fmax.size()), Eigen::NoChange);
      hs.conservativeResize(r0 + static_cast<long>(fmax.size()));
      Gs.bottomRows(fmax.size()).setZero();
      for (size_t i = 0; i < fmax.size(); ++i) {
        const long at = std::find(order.begin(), order.end(), fmax[i].first) - order.begin();
        Gs(r0 + i, nv + 6 * at + 2) = 1.0;
        hs[r0 + i] = fmax[i].second;
      }
    }
    Gr.push_back(Gs);
    hr.push_back(hs);
  }
  Mat T(n_act, n);
  T.leftCols(nv) = M.bottomRows(n_act);
  T.rightCols(6 * k) = -JcT.bottomRows(n_act);
  const Vec bound = p.headroom * p.effort;
  Mat TT(2 * n_act, n);
  TT << T, -T;
  Vec tb(2 * n_act);
  tb << bound - h.tail(n_act), bound + h.tail(n_act);
  Gr.push_back(TT);
  hr.push_back(tb);
  std::vector<long> limited;
  for (long j = 0; j < n_act; ++j)
    if (std::isfinite(p.speed[j])) limited.push_back(j);
  if (!limited.empty()) {
    const long L = static_cast<long>(limited.size());
    Mat rows = Mat::Zero(L, n);
    Vec top(L), vj(L);
    for (long i = 0; i < L; ++i) {
      rows(i, 6 + limited[i]) = p.speed_horizon;
      top[i] = p.headroom * p.speed[limited[i]];
      vj[i] = v[6 + limited[i]];
    }
    Gr.push_back(rows);
    hr.push_back(top - vj);
    Gr.push_back(-rows);
    hr.push_back(top + vj);
  }
  const double T2 = 0.5 * p.speed_horizon * p.speed_horizon;
  for (int pass = 0; pass < 2; ++pass) {
    const double sign = pass == 0 ? 1.0 : -1.0;
    const Vec &bq = pass == 0 ? p.pos_hi : p.pos_lo;
    std::vector<long> has;
    for (long j = 0; j < n_act; ++j)
      if (std::isfinite(bq[j])) has.push_back(j);
    if (has.empty()) continue;
    const long H = static_cast<long>(has.size());
    Mat rows = Mat::Zero(H, n);
    Vec hb(H);
    for (long i = 0; i < H; ++i) {
      rows(i, 6 + has[i]) = sign * T2;
      const double ahead = q[7 + has[i]] + p.speed_horizon * v[6 + has[i]];  // where the joint goes [rad]
      hb[i] = sign * (bq[has[i]] - ahead);
    }
    Gr.push_back(rows);
    hr.push_back(hb);
  }
  long total = 0;
  for (const auto &g : Gr) total += g.rows();
  Mat G(total, n);
  Vec hg(total);
  for (size_t i = 0, row = 0; i < Gr.size(); row += Gr[i].rows(), ++i) {
    G.middleRows(row, Gr[i].rows()) = Gr[i];
    hg.segment(row, Gr[i].rows()) = hr[i];
  }
  Vec x;
  if (!daqp_solve(P, r, G, hg, &A, &b, x)) {  // the limits cannot all be met: the cones kept, torques clipped
    ++failures;
    const Mat none(0, n);
    const Vec nothing(0);
    const bool ok = k ? daqp_solve(P, r, Gr[0], hr[0], &A, &b, x) : daqp_solve(P, r, none, nothing, &A, &b, x);
    if (!ok) {  // nor the cones: the equalities and the tasks by least squares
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
