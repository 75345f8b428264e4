// A planned walk sampled at fixed times, read as biped_pin/sim/constrained.py's
// PlanReference reads it: the sample at or before t, and the configuration interpolated on
// the model's configuration space (velocities and accelerations linearly) between samples.
#pragma once

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

#include <algorithm>

namespace biped_pin {

struct PlanReference {
  const pinocchio::Model &model;
  const double *q, *v, *a;  // (n, nq), (n, nv), (n, nv), row-major
  long n, nq, nv;
  double t0, step;  // the first sample's time and the samples' spacing [s]
  const double *times;

  long index(double t) const {  // the plan sample at or before t (PlanReference.index)
    return std::min(static_cast<long>((t - t0) / step + 1e-9), n - 1);
  }
  template <typename V>
  void at(double t, V &qr, V &vr, V &ar) const {  // PlanReference.at
    const long i = std::min(index(t), n - 2);
    const double s = std::min(std::max((t - times[i]) / step, 0.0), 1.0);
    Eigen::Map<const Eigen::VectorXd> q0(q + i * nq, nq), q1(q + (i + 1) * nq, nq);
    qr = pinocchio::interpolate(model, q0, q1, s);
    for (long j = 0; j < nv; ++j) {
      vr[j] = (1 - s) * v[i * nv + j] + s * v[(i + 1) * nv + j];
      ar[j] = (1 - s) * a[i * nv + j] + s * a[(i + 1) * nv + j];
    }
  }
};

}  // namespace biped_pin
