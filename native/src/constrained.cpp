// biped-pin's compiled constrained plant: the closed loop of
// biped_pin/sim/constrained.py::simulate_biped, a floating-base biped whose soles are
// held by 6D rigid constraints (Pinocchio's constrainedDynamics, Baumgarte-stabilised,
// semi-implicit Euler), tracked by contact-consistent computed torque
// (biped_pin/control/whole_body.py: the law (2.64) with the soles held), its
// double-support split by the QP of biped_pin/sim/wrench_qp.py solved by the same DAQP
// (its C sources, the release the Python reference calls through qpsolvers).
// The Python loop stays the reference; tests compare the two.
//
// Units: q [rad or m], v [rad/s or m/s], a [rad/s^2 or m/s^2], t [s], tau [N m],
// forces [N], moments [N m], the ZMP and centres of pressure [m].

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/serialization.hpp>

#include <Eigen/QR>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "daqp_solve.hpp"
#include "plan_reference.hpp"

namespace nb = nanobind;
using biped_pin::Vec;
using biped_pin::Mat;
using biped_pin::In1;
using biped_pin::In2;
using InI = biped_pin::In<int, 1>;
using biped_pin::owned_array;
using Constraints = std::vector<pinocchio::RigidConstraintModel>;
using ConstraintDatas = std::vector<pinocchio::RigidConstraintData>;

namespace {

constexpr int RIGHT = 1, LEFT = 2;  // plan_sides: bit 1 the right sole held, bit 2 the left

void check(bool ok, const std::string &what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

// The closed loop; see biped_pin/sim/native.py::run_constrained for the arguments.
nb::tuple simulate_constrained(const std::string &archive, In1 times, In1 plan_time, In2 plan_q, In2 plan_v,
                               In2 plan_a, InI plan_sides, int fid_right, int fid_left, double kp, double kv,
                               double dt, double baumgarte_kp, double baumgarte_kd, double prox_accuracy,
                               double prox_mu, int prox_iter, bool qp_split, In2 G_ds, In1 h_ds, In1 w_ds,
                               double regularisation) {
  pinocchio::Model m;
  m.loadFromString(archive);
  pinocchio::Data d(m), law(m);
  const long nq = m.nq, nv = m.nv, n_act = nv - 6, n_plan = static_cast<long>(plan_time.shape(0));
  const long N = static_cast<long>(times.shape(0));
  check(n_plan >= 2, "the plan needs at least two samples");
  check(static_cast<long>(plan_q.shape(0)) == n_plan && static_cast<long>(plan_q.shape(1)) == nq,
        "plan_q: expected (n, nq)");
  check(static_cast<long>(plan_v.shape(0)) == n_plan && static_cast<long>(plan_v.shape(1)) == nv,
        "plan_v: expected (n, nv)");
  check(static_cast<long>(plan_a.shape(0)) == n_plan && static_cast<long>(plan_a.shape(1)) == nv,
        "plan_a: expected (n, nv)");
  check(static_cast<long>(plan_sides.shape(0)) == n_plan, "plan_sides: expected one code per plan sample");
  check(fid_right >= 0 && fid_right < static_cast<int>(m.nframes) && fid_left >= 0 &&
            fid_left < static_cast<int>(m.nframes), "sole frame ids out of range");
  const long nx = n_act + 12;
  check(static_cast<long>(G_ds.shape(1)) == nx && static_cast<long>(h_ds.shape(0)) == static_cast<long>(G_ds.shape(0)),
        "G_ds, h_ds: expected (rows, nv + 6) and (rows,)");
  check(static_cast<long>(w_ds.shape(0)) == nx, "w_ds: expected nv + 6 weights");
  const Mat G = Eigen::Map<const Mat>(G_ds.data(), G_ds.shape(0), nx);
  const Vec h = Eigen::Map<const Vec>(h_ds.data(), h_ds.shape(0));
  const Vec w = Eigen::Map<const Vec>(w_ds.data(), nx);

  const biped_pin::PlanReference plan{m, plan_q.data(), plan_v.data(), plan_a.data(), n_plan, nq, nv, plan_time.data()[0],
                  plan_time.data()[1] - plan_time.data()[0], plan_time.data()};
  const int fid[2] = {fid_right, fid_left};

  auto q_out = owned_array({size_t(N), size_t(nq)}, 0.0), qr_out = owned_array({size_t(N), size_t(nq)}, 0.0);
  auto v_out = owned_array({size_t(N), size_t(nv)}, 0.0), a_out = owned_array({size_t(N), size_t(nv)}, 0.0);
  auto tau_out = owned_array({size_t(N), size_t(n_act)}, 0.0), f_out = owned_array({size_t(N), 3}, 0.0);
  auto soles_out = owned_array({size_t(N), 2, 3}, 0.0), cop_out = owned_array({size_t(N), 2, 3}, std::nan(""));
  auto zmp_out = owned_array({size_t(N), 2}, 0.0), err_out = owned_array({size_t(N)}, 0.0);
  double *Qo = q_out.data(), *Ro = qr_out.data(), *Vo = v_out.data(), *Ao = a_out.data(), *To = tau_out.data();
  double *Fo = f_out.data(), *So = soles_out.data(), *Co = cop_out.data(), *Zo = zmp_out.data(), *Eo = err_out.data();

  Vec q = Eigen::Map<const Vec>(plan_q.data(), nq), v = Vec::Zero(nv);
  Vec qr(nq), vr(nv), ar(nv), a_star(nv), tau(n_act), tau_full = Vec::Zero(nv);
  const Vec effort = m.effortLimit.tail(n_act);  // [N m]
  pinocchio::ProximalSettings prox(prox_accuracy, prox_mu, prox_iter);
  Constraints models;
  ConstraintDatas datas;
  int active = -1, sides = 0, fallbacks = 0;
  long N_run = N;
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jside(6, nv);

  for (long k = 0; k < N; ++k) {
    const double t = times.data()[k];
    if (!(q.allFinite() && v.allFinite())) {
      N_run = k;  // the state diverged: the run ends here, the verdict says so
      break;
    }
    sides = plan_sides.data()[plan.index(t)];
    check(sides >= 1 && sides <= 3, "plan_sides: expected 1 (right), 2 (left) or 3 (both)");
    if (sides != active) {  // the constraints of the soles on the floor, where they are now
      pinocchio::framesForwardKinematics(m, d, q);
      models.clear();
      datas.clear();
      for (int s = 0; s < 2; ++s) {
        if (!(sides & (s == 0 ? RIGHT : LEFT))) continue;
        const pinocchio::Frame &f = m.frames[fid[s]];
        pinocchio::RigidConstraintModel cm(pinocchio::CONTACT_6D, m, f.parentJoint, f.placement, 0, d.oMf[fid[s]],
                                           pinocchio::LOCAL);
        cm.baumgarte_corrector_parameters() = pinocchio::BaumgarteCorrectorParametersTpl<double>(baumgarte_kp, baumgarte_kd);
        models.push_back(cm);
      }
      for (const auto &cm : models) datas.emplace_back(cm);
      pinocchio::initConstraintDynamics(m, d, models, datas);
      active = sides;
    }
    plan.at(t, qr, vr, ar);

    // The law (ContactConsistentCT.torque): a* of the error dynamics, then the split of
    // M a* + h = S^T tau + J^T lambda.
    a_star = ar + kv * (vr - v) + kp * pinocchio::difference(m, q, qr);
    pinocchio::computeAllTerms(m, law, q, v);
    law.M.triangularView<Eigen::StrictlyLower>() = law.M.transpose().triangularView<Eigen::StrictlyLower>();
    const int n_soles = sides == 3 ? 2 : 1;
    Mat Aw = Mat::Zero(nv, n_act + 6 * n_soles);
    Aw.block(6, 0, n_act, n_act).setIdentity();
    for (int s = 0, col = 0; s < 2; ++s) {
      if (!(sides & (s == 0 ? RIGHT : LEFT))) continue;
      Jside.setZero();
      pinocchio::getFrameJacobian(m, law, fid[s], pinocchio::LOCAL, Jside);
      Aw.block(0, n_act + 6 * col, nv, 6) = Jside.transpose();
      ++col;
    }
    const Vec bw = law.M * a_star + law.nle;
    Vec x;
    bool solved = false;
    if (qp_split && n_soles == 2) {
      const Mat W = w.asDiagonal();
      solved = biped_pin::daqp_solve(W, Vec::Zero(nx), G, h, &Aw, &bw, x);
      if (!solved) {  // no wrench inside the constraints realises a*: the closest that does
        const Mat P = Aw.transpose() * Aw + regularisation * Mat(w.asDiagonal());
        solved = biped_pin::daqp_solve(P, -(Aw.transpose() * bw), G, h, nullptr, nullptr, x);
        ++fallbacks;
      }
    }
    if (!solved) x = Eigen::CompleteOrthogonalDecomposition<Mat>(Aw).solve(bw);
    // The joints' torques saturate at the model's effort limits [N m], as in the Python loop.
    tau = x.head(n_act).cwiseMax(-effort).cwiseMin(effort);

    // The plant.
    tau_full.tail(n_act) = tau;
    const Vec a = pinocchio::constraintDynamics(m, d, q, v, tau_full, models, datas, prox);
    Eigen::Vector3d F = Eigen::Vector3d::Zero(), Mo = Eigen::Vector3d::Zero();
    for (int s = 0, c = 0; s < 2; ++s) {
      if (!(sides & (s == 0 ? RIGHT : LEFT))) continue;
      const Eigen::Matrix<double, 6, 1> lam = d.lambda_c.segment<6>(6 * c++);
      pinocchio::updateFramePlacement(m, d, fid[s]);
      const pinocchio::SE3 &P = d.oMf[fid[s]];
      const pinocchio::Force wr = P.act(pinocchio::Force(lam.head<3>(), lam.tail<3>()));
      F += wr.linear();
      Mo += wr.angular();
      for (int j = 0; j < 3; ++j) So[(k * 2 + s) * 3 + j] = wr.linear()[j];
      if (lam[2] > 0) {  // the sole's CoP (-m_y / f_z, m_x / f_z) in its frame, then on the floor
        const Eigen::Vector3d p = P.act(Eigen::Vector3d(-lam[4] / lam[2], lam[3] / lam[2], 0.0));
        for (int j = 0; j < 3; ++j) Co[(k * 2 + s) * 3 + j] = p[j];
      }
    }
    for (long j = 0; j < nv; ++j) Ao[k * nv + j] = a[j], Vo[k * nv + j] = v[j];
    for (long j = 0; j < nq; ++j) Qo[k * nq + j] = q[j], Ro[k * nq + j] = qr[j];
    for (long j = 0; j < n_act; ++j) To[k * n_act + j] = tau[j];
    for (int j = 0; j < 3; ++j) Fo[k * 3 + j] = F[j];
    if (F[2] > 0) {  // no ZMP where the ground would have to pull
      Zo[k * 2] = -Mo[1] / F[2];
      Zo[k * 2 + 1] = Mo[0] / F[2];
    }
    Eo[k] = pinocchio::difference(m, q, qr).cwiseAbs().maxCoeff();
    v = v + dt * a;
    q = pinocchio::integrate(m, q, v * dt);
  }
  return nb::make_tuple(N_run, fallbacks, q_out, v_out, a_out, qr_out, tau_out, f_out, soles_out, cop_out, zmp_out,
                        err_out);
}

NB_MODULE(constrained, mod) {
  mod.doc() = "biped-pin's compiled constrained plant (soles held, contact-consistent computed torque)";
  mod.attr("PIN_VERSION") = BIPED_PIN_PIN_VERSION;
  mod.attr("DAQP_VERSION") = BIPED_PIN_DAQP_VERSION;
  mod.def("simulate_constrained", &simulate_constrained,
          "The constrained plant's closed loop: semi-implicit Euler, contact-consistent computed torque.");
}
