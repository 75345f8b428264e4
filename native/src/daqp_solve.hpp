// One DAQP solve set up as qpsolvers' daqp_solve_qp sets it up (the Python references
// call DAQP through qpsolvers): the rows of G x <= h first, then the equalities A x = b
// (sense 5), lower bounds -1e30. DAQP's C sources are the release the daqp wheel builds.
#pragma once

#include <Eigen/Core>

#include <vector>

extern "C" {
#include "api.h"
}

namespace biped_pin {

using Vec = Eigen::VectorXd;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// True if DAQP found the optimum (x then holds it). G may have no rows; A and b may be null.
inline bool daqp_solve(Mat H, Vec f, const Mat &G, const Vec &h, const Mat *A, const Vec *b, Vec &x) {
  const int n = static_cast<int>(H.rows());
  const int m_in = static_cast<int>(G.rows()), m_eq = A ? static_cast<int>(A->rows()) : 0, m = m_in + m_eq;
  Mat C(m, n);
  Vec upper(m), lower = Vec::Constant(m, -1e30);
  std::vector<int> sense(m, 0);
  C.topRows(m_in) = G;
  upper.head(m_in) = h;
  if (A) {
    C.bottomRows(m_eq) = *A;
    upper.tail(m_eq) = *b;
    for (int i = m_in; i < m; ++i) sense[i] = 5;
  }
  Vec lam(m);
  x.resize(n);
  DAQPProblem qp = {n, m, 0, H.data(), f.data(), C.data(), upper.data(), lower.data(), sense.data(), nullptr, 0, 0};
  DAQPSettings settings;
  daqp_default_settings(&settings);
  DAQPResult res = {x.data(), lam.data(), 0, 0, 0, 0, 0, 0, 0};
  daqp_quadprog(&res, &qp, &settings);
  return res.exitflag > 0;
}

// DAQP on its own layout: `ms` simple bounds on the first ms variables (the first ms entries
// of upper, lower and sense), then the rows of C between lower and upper (sense 5: an
// equality at upper). True if DAQP found the optimum (x then holds it).
inline bool daqp_general(Mat H, Vec f, int ms, const Mat &C, Vec upper, Vec lower, std::vector<int> sense, Vec &x) {
  const int n = static_cast<int>(H.rows()), m = static_cast<int>(upper.size());
  Vec lam(m);
  x.resize(n);
  DAQPProblem qp = {n, m, ms, H.data(), f.data(), const_cast<double *>(C.data()), upper.data(), lower.data(),
                    sense.data(), nullptr, 0, 0};
  DAQPSettings settings;
  daqp_default_settings(&settings);
  DAQPResult res = {x.data(), lam.data(), 0, 0, 0, 0, 0, 0, 0};
  daqp_quadprog(&res, &qp, &settings);
  return res.exitflag > 0;
}

}  // namespace biped_pin
