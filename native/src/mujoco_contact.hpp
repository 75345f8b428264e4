// MuJoCo's side of the compiled contact loops: its steps with its warnings read after
// each one (biped_pin/sim/mujoco_watch.py), and the soles' wrenches from its contacts
// (biped_pin/sim/contact_forces.py::sole_wrenches), the same operations in the same order.
//
// Units: forces [N], moments [N m], lengths [m].
#pragma once

#include <mujoco/mujoco.h>

#include <cmath>

namespace biped_pin {

// sole_wrenches of contact_forces.py: each sole's world force [N] and CoP [m] (NaN where it
// does not press), the ZMP [m] ((0, 0, 0) where the ground would pull).
inline void sole_wrenches(const mjModel *m, mjData *d, const int *geom_foot, double *F, double *cop, double *zmp) {
  double M[6] = {0, 0, 0, 0, 0, 0}, force6[6];
  for (int j = 0; j < 6; ++j) F[j] = 0.0;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact &con = d->contact[c];
    const int g1 = geom_foot[con.geom1], g2 = geom_foot[con.geom2];
    const int foot = (g1 == 0 || g2 == 0) ? 0 : (g1 == 1 || g2 == 1) ? 1 : -1;
    if (foot < 0) continue;
    mj_contactForce(m, d, c, force6);
    double f[3];
    for (int i = 0; i < 3; ++i)  // frame^T force: on geom2, world frame
      f[i] = con.frame[i] * force6[0] + con.frame[3 + i] * force6[1] + con.frame[6 + i] * force6[2];
    if (g1 == foot)
      for (double &x : f) x = -x;
    const double *r = con.pos;
    for (int i = 0; i < 3; ++i) F[3 * foot + i] += f[i];
    M[3 * foot] += r[1] * f[2] - r[2] * f[1];
    M[3 * foot + 1] += r[2] * f[0] - r[0] * f[2];
    M[3 * foot + 2] += r[0] * f[1] - r[1] * f[0];
  }
  for (int j = 0; j < 2; ++j) {
    const double fz = F[3 * j + 2];
    if (fz > 0) cop[3 * j] = -M[3 * j + 1] / fz, cop[3 * j + 1] = M[3 * j] / fz, cop[3 * j + 2] = 0.0;
  }
  const double Fz = F[2] + F[5];
  zmp[0] = zmp[1] = zmp[2] = 0.0;
  if (Fz > 0) zmp[0] = -(M[1] + M[4]) / Fz, zmp[1] = (M[0] + M[3]) / Fz;
}

// The soles' wrenches over one control period (contact_forces.py::PeriodWrench): each
// step's force and CoP added (add), then the mean force [N] and the CoP of the summed
// normal forces [m] (NaN where the sole pressed at no step) written out (mean).
struct PeriodWrench {
  double F[6] = {0, 0, 0, 0, 0, 0}, fzc[6] = {0, 0, 0, 0, 0, 0}, fz[2] = {0, 0};
  int n = 0;
  void add(const double *Fs, const double *cop) {
    for (int j = 0; j < 6; ++j) F[j] += Fs[j];
    for (int j = 0; j < 2; ++j) {
      const double f = Fs[3 * j + 2];
      if (f > 0) fz[j] += f, fzc[3 * j] += f * cop[3 * j], fzc[3 * j + 1] += f * cop[3 * j + 1];
    }
    ++n;
  }
  void mean(double *Fm, double *Cm) const {
    for (int j = 0; j < 6; ++j) Fm[j] = n > 0 ? F[j] / n : 0.0;
    for (int j = 0; j < 2; ++j) {
      if (fz[j] > 0) Cm[3 * j] = fzc[3 * j] / fz[j], Cm[3 * j + 1] = fzc[3 * j + 1] / fz[j], Cm[3 * j + 2] = 0.0;
      else Cm[3 * j] = Cm[3 * j + 1] = Cm[3 * j + 2] = std::nan("");
    }
  }
};

// `substeps` MuJoCo steps; the number done at the first of MuJoCo's warnings or a
// non-finite acceleration (0: none). With `geom_foot` and `period`, each step's sole
// wrenches (those of the state it stepped from) are added to `period`.
inline int advance(const mjModel *m, mjData *d, int substeps, const int *geom_foot = nullptr,
                   PeriodWrench *period = nullptr) {
  for (int j = 0; j < substeps; ++j) {
    mj_step(m, d);
    if (geom_foot != nullptr && period != nullptr) {
      double F[6], cop[6] = {0, 0, 0, 0, 0, 0}, zmp[3];
      sole_wrenches(m, d, geom_foot, F, cop, zmp);
      period->add(F, cop);
    }
    bool bad = false;
    for (int w = 0; w < mjNWARNING; ++w) bad = bad || d->warning[w].number > 0;
    for (int i = 0; i < m->nv && !bad; ++i) bad = !std::isfinite(d->qacc[i]);
    if (bad) return j + 1;
  }
  return 0;
}

}  // namespace biped_pin
