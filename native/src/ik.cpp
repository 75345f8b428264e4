// A sequence of damped-least-squares IK solves, compiled: biped_pin/kinematics/numeric.py's
// solve_numeric_ik, sample after sample, each warm-started from the last one's answer,
// on the pin wheel's libpinocchio. The same iteration: the tasks' errors and Jacobians
// (frames LOCAL_WORLD_ALIGNED, the error (translation, log3 of the rotation); the centre
// of mass), weighted and stacked, dq = J^T (J J^T + damping I)^-1 e, integrated on the
// configuration space, the limited joints clipped; stop when every task's error is below
// tol. The Python solver stays the reference; tests compare the two.
//
// Units: q [rad or m], errors [m or rad], targets [m] and rotation matrices.

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/spatial/explog.hpp>
#include <pinocchio/serialization.hpp>

#include <Eigen/Cholesky>

#include "arrays.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace nb = nanobind;
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using biped_pin::In1;
using biped_pin::In2;
using biped_pin::In3;
using InI2 = biped_pin::In<int, 2>;
using InB2 = biped_pin::In<bool, 2>;
using InB1 = biped_pin::In<bool, 1>;

// Solve N samples in order. Per task slot t: frame[n, t] (a frame id, or -1 for the centre
// of mass), mask[t] (6 flags; the first 3 for the CoM), weight[n, t], and target[n, t]
// (12 numbers: the rotation row-major, then the translation; a CoM target in the last 3).
// Returns (Q (N, nq), iterations per sample, the sample that failed or -1, its worst task
// slot, that task's remaining error).
nb::tuple solve_sequence(const std::string &archive, In1 q_init, InI2 frame, InB2 mask, In2 weight, In3 target,
                         InB1 limited, double tol, int max_iter, double damping) {
  pinocchio::Model m;
  m.loadFromString(archive);
  pinocchio::Data d(m);
  const long N = static_cast<long>(frame.shape(0)), T = static_cast<long>(frame.shape(1));
  if (static_cast<long>(q_init.shape(0)) != m.nq) throw std::invalid_argument("q_init: expected nq values");
  if (static_cast<long>(mask.shape(0)) != T || mask.shape(1) != 6) throw std::invalid_argument("mask: expected (T, 6)");
  if (static_cast<long>(weight.shape(0)) != N || static_cast<long>(weight.shape(1)) != T)
    throw std::invalid_argument("weight: expected (N, T)");
  if (static_cast<long>(target.shape(0)) != N || static_cast<long>(target.shape(1)) != T || target.shape(2) != 12)
    throw std::invalid_argument("target: expected (N, T, 12)");
  if (static_cast<long>(limited.shape(0)) != m.nq) throw std::invalid_argument("limited: expected nq flags");
  for (long i = 0; i < N * T; ++i)
    if (frame.data()[i] < -1 || frame.data()[i] >= static_cast<int>(m.nframes))
      throw std::invalid_argument("frame id out of range");
  long rows = 0;
  std::vector<std::vector<int>> sel(T);
  for (long t = 0; t < T; ++t) {
    for (int k = 0; k < 6; ++k)
      if (mask.data()[6 * t + k]) sel[t].push_back(k);
    rows += static_cast<long>(sel[t].size());
  }
  auto Q = biped_pin::owned_array({size_t(N), size_t(m.nq)});
  std::vector<int> iterations(N, 0);
  long failed = -1, worst_task = -1;
  double worst_error = 0.0;
  {
    nb::gil_scoped_release release;
    Vec q = Eigen::Map<const Vec>(q_init.data(), m.nq);
    Mat J(rows, m.nv), Jf(6, m.nv), JJt(rows, rows);
    Vec E(rows);
    Eigen::Matrix<double, 6, 1> e6;
    for (long n = 0; n < N && failed < 0; ++n) {
      bool done = false;
      double worst = INFINITY;
      long worst_t = -1;
      for (int it = 0; it < max_iter; ++it) {
        pinocchio::computeJointJacobians(m, d, q);
        pinocchio::updateFramePlacements(m, d);
        worst = -1.0;
        long r = 0;
        for (long t = 0; t < T; ++t) {
          const int fid = frame.data()[n * T + t];
          const double *tg = target.data() + 12 * (n * T + t);
          const double w = weight.data()[n * T + t];
          if (fid < 0) {  // the centre of mass
            const Eigen::Vector3d c = pinocchio::centerOfMass(m, d, q);
            const Mat Jc = pinocchio::jacobianCenterOfMass(m, d, q);
            for (int k = 0; k < 3; ++k) e6[k] = tg[9 + k] - c[k];
            Jf.topRows(3) = Jc;
          } else {
            const pinocchio::SE3 &M = d.oMf[fid];
            Eigen::Matrix3d R;
            R << tg[0], tg[1], tg[2], tg[3], tg[4], tg[5], tg[6], tg[7], tg[8];
            for (int k = 0; k < 3; ++k) e6[k] = tg[9 + k] - M.translation()[k];
            const Eigen::Matrix3d dR = R * M.rotation().transpose();
            e6.tail<3>() = pinocchio::log3(dR);
            Jf.setZero();
            pinocchio::getFrameJacobian(m, d, fid, pinocchio::LOCAL_WORLD_ALIGNED, Jf);
          }
          double size = 0.0;
          for (int k : sel[t]) {
            size = std::max(size, std::abs(e6[k]));
            E[r] = w * e6[k];
            J.row(r) = w * Jf.row(k);
            ++r;
          }
          if (size > worst) worst = size, worst_t = t;
        }
        if (worst < tol) {
          iterations[n] = it;
          done = true;
          break;
        }
        JJt.noalias() = J * J.transpose();
        JJt.diagonal().array() += damping;
        const Vec dq = J.transpose() * JJt.partialPivLu().solve(E);
        q = pinocchio::integrate(m, q, dq);
        for (long i = 0; i < m.nq; ++i)
          if (limited.data()[i]) q[i] = std::min(std::max(q[i], m.lowerPositionLimit[i]), m.upperPositionLimit[i]);
      }
      if (!done) {
        failed = n, worst_task = worst_t, worst_error = worst;
        break;
      }
      for (long i = 0; i < m.nq; ++i) Q.data()[n * m.nq + i] = q[i];
    }
  }
  auto its = biped_pin::owned_array<int>({size_t(N)});
  for (long n = 0; n < N; ++n) its.data()[n] = iterations[n];
  return nb::make_tuple(Q, its, failed, worst_task, worst_error);
}

NB_MODULE(ik, mod) {
  mod.doc() = "biped-pin's compiled damped-least-squares IK over a sequence of targets";
  mod.attr("PIN_VERSION") = BIPED_PIN_PIN_VERSION;
  mod.def("solve_sequence", &solve_sequence, "Damped least squares sample after sample, warm-started.");
}
