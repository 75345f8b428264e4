// The thesis robot's joint rates from its task rates, compiled: qd = J^-1 xd and
// qdd = J^-1 (xdd - Jdot qd) for the 7 task coordinates (x_cg, y_cg, z_cg, phi_x, x_p,
// z_p, phi_p) of section 2.4, (2.2)-(2.7), (2.11), (2.25). The same formulas as
// biped_pin/kinematics/task_space.py (task_jacobian, jacobian_rate_product and the
// block-triangular solve), which stays the reference; tests compare the two.
// No Pinocchio: pure numerics, like biped_pin.planners.
//
// Units: q [rad], qd [rad/s], qdd [rad/s^2]; task rates [m/s, rad/s] and [m/s^2, rad/s^2];
// lengths [m].

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include "arrays.hpp"

#include <cmath>
#include <stdexcept>

namespace nb = nanobind;
using biped_pin::In1;
using biped_pin::In2;

namespace {

// A^-1 r for a 3x3 A (row-major) by the adjugate over the determinant, as task_space._cramer.
void cramer(const double A[3][3], const double r[3], double out[3]) {
  const double a = A[0][0], b = A[0][1], c = A[0][2], d = A[1][0], e = A[1][1], f = A[1][2];
  const double g = A[2][0], h = A[2][1], i = A[2][2];
  const double c0 = e * i - f * h, c1 = f * g - d * i, c2 = d * h - e * g;
  const double det = a * c0 + b * c1 + c * c2;
  out[0] = (c0 * r[0] + (c * h - b * i) * r[1] + (b * f - c * e) * r[2]) / det;
  out[1] = (c1 * r[0] + (a * i - c * g) * r[1] + (c * d - a * f) * r[2]) / det;
  out[2] = (c2 * r[0] + (b * g - a * h) * r[1] + (a * e - b * d) * r[2]) / det;
}

// x = J^-1 b by J's structure: y_cg on q4 alone; x_cg, z_cg, phi_x on q1..q4; the swing
// sole on q1..q3, q5..q7 (task_space._solve).
void solve(const double J[7][7], const double b[7], double x[7]) {
  static const int stance[3] = {0, 2, 3}, swing[3] = {4, 5, 6};
  x[3] = b[1] / J[1][3];
  double A[3][3], r[3], y[3];
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) A[k][j] = J[stance[k]][j];
    r[k] = b[stance[k]] - J[stance[k]][3] * x[3];
  }
  cramer(A, r, y);
  x[0] = y[0], x[1] = y[1], x[2] = y[2];
  for (int k = 0; k < 3; ++k) {
    const double *row = J[swing[k]];
    for (int j = 0; j < 3; ++j) A[k][j] = row[4 + j];
    r[k] = b[swing[k]] - (row[0] * x[0] + row[1] * x[1] + row[2] * x[2] + row[3] * x[3]);
  }
  cramer(A, r, y);
  x[4] = y[0], x[5] = y[1], x[6] = y[2];
}

}  // namespace

// (qd, qdd) for N samples; lengths = (l0, l1, l2, l3, l4) of Table 2.1 [m].
nb::tuple joint_rates(In2 Q, In2 Xd, In2 Xdd, In1 lengths) {
  const size_t n = Q.shape(0);
  if (Q.shape(1) != 7 || Xd.shape(0) != n || Xd.shape(1) != 7 || Xdd.shape(0) != n || Xdd.shape(1) != 7)
    throw std::invalid_argument("Q, Xd, Xdd: expected (N, 7) each");
  if (lengths.shape(0) != 5) throw std::invalid_argument("lengths: expected (l0, l1, l2, l3, l4)");
  const double l0 = lengths.data()[0], l1 = lengths.data()[1], l2 = lengths.data()[2], l4 = lengths.data()[4];
  auto QD = biped_pin::owned_array({n, 7}), QDD = biped_pin::owned_array({n, 7});
  {
    nb::gil_scoped_release release;
    for (size_t k = 0; k < n; ++k) {
      const double *q = Q.data() + 7 * k;
      const double a1 = q[0], a12 = a1 + q[1], a123 = a12 + q[2], a1235 = a123 + q[4], a12356 = a1235 + q[5];
      const double a123567 = a12356 + q[6];
      const double c1 = std::cos(a1), s1 = std::sin(a1), c12 = std::cos(a12), s12 = std::sin(a12);
      const double cA = std::cos(a123), sA = std::sin(a123), c4 = std::cos(q[3]), s4 = std::sin(q[3]);
      const double c5 = std::cos(a1235), s5 = std::sin(a1235), c6 = std::cos(a12356), s6 = std::sin(a12356);
      const double c7 = std::cos(a123567), s7 = std::sin(a123567);
      double J[7][7] = {};
      // The stance leg's terms l1 sin(q1) + l2 sin(q12) (rows x_cg, x_p) and l0 + l1 cos + l2 cos (z_cg, z_p).
      for (int row : {0, 4}) {
        J[row][0] += l1 * c1 + l2 * c12;
        J[row][1] += l2 * c12;
      }
      for (int row : {2, 5}) {
        J[row][0] += -l1 * s1 - l2 * s12;
        J[row][1] += -l2 * s12;
      }
      // The swing leg's terms, subtracted (x_p, z_p).
      const double sw_x[3] = {l2 * c5, l1 * c6, l0 * c7}, sw_z[3] = {l2 * s5, l1 * s6, l0 * s7};
      const int last[3] = {4, 5, 6};  // S1235, S12356, S123567: q1..q3 and q5 up to this joint
      for (int t = 0; t < 3; ++t) {
        for (int j = 0; j < 3; ++j) J[4][j] -= sw_x[t], J[5][j] += sw_z[t];
        for (int j = 4; j <= last[t]; ++j) J[4][j] -= sw_x[t], J[5][j] += sw_z[t];
      }
      // The torso point: l4 sin(A) cos(q4), l3 - l4 sin(q4), l4 cos(A) cos(q4), A = q1 + q2 + q3.
      for (int j = 0; j < 3; ++j) J[0][j] += l4 * cA * c4, J[2][j] += -l4 * sA * c4, J[3][j] = 1.0;
      J[0][3] += -l4 * sA * s4;
      J[2][3] += -l4 * cA * s4;
      J[1][3] = -l4 * c4;
      for (int j : {0, 1, 2, 4, 5, 6}) J[6][j] = 1.0;

      const double *xd = Xd.data() + 7 * k, *xdd = Xdd.data() + 7 * k;
      double *qd = QD.data() + 7 * k, *qdd = QDD.data() + 7 * k;
      solve(J, xd, qd);
      // Jdot qd (task_space.jacobian_rate_product): -coef f(S q) (S qd)^2 per term.
      const double w1 = qd[0], w12 = w1 + qd[1], a = w12 + qd[2], b = qd[3], w5 = a + qd[4], w6 = w5 + qd[5];
      const double w7 = w6 + qd[6];
      const double st_x = -l1 * s1 * w1 * w1 - l2 * s12 * w12 * w12, st_z = -l1 * c1 * w1 * w1 - l2 * c12 * w12 * w12;
      double jd[7] = {};
      jd[0] = st_x + l4 * (-sA * c4 * a * a - cA * s4 * 2 * a * b - sA * c4 * b * b);
      jd[2] = st_z + l4 * (-cA * c4 * a * a + sA * s4 * 2 * a * b - cA * c4 * b * b);
      jd[1] = l4 * s4 * b * b;
      jd[4] = st_x + l2 * s5 * w5 * w5 + l1 * s6 * w6 * w6 + l0 * s7 * w7 * w7;
      jd[5] = st_z + l2 * c5 * w5 * w5 + l1 * c6 * w6 * w6 + l0 * c7 * w7 * w7;
      double rhs[7];
      for (int i = 0; i < 7; ++i) rhs[i] = xdd[i] - jd[i];
      solve(J, rhs, qdd);
    }
  }
  return nb::make_tuple(QD, QDD);
}

NB_MODULE(rates, m) {
  m.doc() = "The thesis robot's joint rates from its task rates (section 2.4), compiled";
  m.def("joint_rates", &joint_rates, nb::arg("Q"), nb::arg("Xd"), nb::arg("Xdd"), nb::arg("lengths"),
        "(qd, qdd) = (J^-1 xd, J^-1 (xdd - Jdot qd)) per sample.");
}
