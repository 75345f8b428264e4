// The spring-foot pendulum's CoG plan, section 3.4, compiled: the loop of
// biped_pin/planners/cog_plan.py::plan_cog_x (method "zoh"), the plant and the
// observer (3.31) advanced by their exact zero-order-hold discretisation
// z(k+1) = Phi z(k) + Gamma u(k), u = k (target - estimate) (3.35) bounded by
// |u| <= u_max [m/s^2]. Pure numerics: no Pinocchio. The Python loop stays the reference.

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <stdexcept>

#include "arrays.hpp"

namespace nb = nanobind;
using biped_pin::In1;
using biped_pin::In2;

namespace {

nb::tuple zoh_plan(In2 phi, In1 gamma, In1 k, double kt, In1 z0, size_t n, double u_max) {
  if (phi.shape(0) != 8 || phi.shape(1) != 8 || gamma.shape(0) != 8 || k.shape(0) != 4 || z0.shape(0) != 8)
    throw std::invalid_argument("expected Phi (8, 8), Gamma (8,), k (4,), z0 (8,)");
  auto states = biped_pin::owned_array({n + 1, 4}), estimates = biped_pin::owned_array({n + 1, 4});
  auto us = biped_pin::owned_array({n + 1});
  auto sat = biped_pin::owned_array<bool>({n + 1}, false);
  const double *P = phi.data(), *G = gamma.data(), *K = k.data();
  double z[8], w[8];
  for (int j = 0; j < 8; ++j) z[j] = z0.data()[j];
  for (size_t i = 0; i <= n; ++i) {
    double ke = 0.0;
    for (int j = 0; j < 4; ++j) ke += K[j] * z[4 + j];
    double u = kt - ke;  // (3.35) on the observer's estimate
    if (std::fabs(u) >= u_max) {
      u = std::copysign(u_max, u);
      sat.data()[i] = true;
    }
    us.data()[i] = u;
    for (int j = 0; j < 4; ++j) {
      states.data()[4 * i + j] = z[j];
      estimates.data()[4 * i + j] = z[4 + j];
    }
    if (i == n) break;
    for (int r = 0; r < 8; ++r) {
      double s = 0.0;
      for (int c = 0; c < 8; ++c) s += P[8 * r + c] * z[c];
      w[r] = s + G[r] * u;
    }
    for (int j = 0; j < 8; ++j) z[j] = w[j];
  }
  return nb::make_tuple(states, estimates, us, sat);
}

}  // namespace

NB_MODULE(cogplan, m) {
  m.doc() = "biped-pin's compiled CoG plan (no Pinocchio)";
  m.def("zoh_plan", &zoh_plan, nb::arg("phi"), nb::arg("gamma"), nb::arg("k"), nb::arg("kt"), nb::arg("z0"),
        nb::arg("n"), nb::arg("u_max"), "The pendulum-and-observer plan, ZOH, bounded input.");
}
