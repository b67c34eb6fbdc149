#include "springbok/sim/leg_sim.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>

#include <Eigen/LU>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "springbok/model/actuator.hpp"
#include "springbok/model/battery.hpp"
#include "springbok/model/impact.hpp"

namespace springbok::sim {

using model::Vec2;
using model::Vec3;

namespace {

// ODE state: q (3), v (3), then energy integrals, all in the error control.
constexpr int kNy = 11;
constexpr int kQ = 0, kV = 3, kEBatt = 6, kERegen = 7, kECopper = 8, kEFric = 9, kEContact = 10;

// Root functions; the meaning of 0-2 depends on the phase (see root_values()).
constexpr int kNumRoots = 12;
constexpr int kRootPrimary = 0;   // flight: tip z; stick/slide: normal force; compliant: tip z
constexpr int kRootSecond = 1;    // stick: mu fn - ft; slide: tip tangential velocity
constexpr int kRootThird = 2;     // stick: mu fn + ft
constexpr int kRootHipMax = 3, kRootHipMin = 4, kRootKneeMax = 5, kRootKneeMin = 6;
constexpr int kRootKnee = 7, kRootHip = 8, kRootGuide = 9;
constexpr int kRootCurrentHip = 10, kRootCurrentKnee = 11;  // |i_q demanded| = limit: the clamp's kink

/// Contact modes of a tip on the ground with zero normal velocity (Impl::contact_mode).
enum class ContactMode { kFree, kStick, kSlide, kSlideNegative, kSlidePositive, kJam };

}  // namespace

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kFlight: return "flight";
    case Phase::kStick: return "stick";
    case Phase::kSlide: return "slide";
    case Phase::kCompliant: return "compliant_contact";
    case Phase::kClamped: return "base_clamped";
  }
  return "?";
}

const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::kTouchdown: return "touchdown";
    case EventKind::kLiftoff: return "liftoff";
    case EventKind::kSlip: return "slip";
    case EventKind::kStick: return "stick";
    case EventKind::kSlideReversal: return "slide_reversal";
    case EventKind::kEndStop: return "end_stop";
    case EventKind::kKneeGround: return "knee_ground";
    case EventKind::kHipGround: return "hip_ground";
    case EventKind::kGuideEnd: return "guide_lower_end";
    case EventKind::kContactStart: return "contact_start";
    case EventKind::kContactEnd: return "contact_end";
    case EventKind::kJam: return "painleve_jam";
  }
  return "?";
}

const char* to_string(Termination t) {
  switch (t) {
    case Termination::kDuration: return "duration";
    case Termination::kSettled: return "settled";
    case Termination::kKneeGround: return "knee_ground";
    case Termination::kHipGround: return "hip_ground";
    case Termination::kGuideEnd: return "guide_lower_end";
    case Termination::kTooManyEvents: return "too_many_events";
    case Termination::kIntegratorFailure: return "integrator_failure";
    case Termination::kControllerFinished: return "controller_finished";
  }
  return "?";
}

const Event* RunResult::first(EventKind k) const {
  for (const Event& e : events)
    if (e.kind == k) return &e;
  return nullptr;
}

double mechanical_energy(const model::Model& m, const LegState& s) {
  return model::kinetic_energy(m, s.q, s.v) + model::potential_energy(m, s.q);
}

struct LegSimulator::Impl {
  model::Model m;
  SimConfig cfg;
  double tick_s;
  double compliant_damping_n_s_per_m;

  SUNContext ctx = nullptr;
  N_Vector y = nullptr, abstol = nullptr;
  void* adams = nullptr;
  void* bdf = nullptr;
  void* mem = nullptr;  // the active one
  SUNMatrix A_adams = nullptr, A_bdf = nullptr;
  SUNLinearSolver LS_adams = nullptr, LS_bdf = nullptr;
  SUNNonlinearSolver NLS_adams = nullptr;
  std::string last_error;

  // Hybrid state besides y.
  Phase phase = Phase::kFlight;
  JointCommands cmd{};
  Vec2 anchor = Vec2::Zero();  // stick: the held tip point
  double slide_sigma = 1;      // slide: direction of the tip's tangential velocity
  // Flight: the touchdown root is the tip this far below the ground. A flight that
  // begins at a lift-off starts on the ground (within the stance's drift tolerance, either
  // side), and CVODE reports no root whose function starts at or below zero: when such a
  // tip turned into the ground (its normal acceleration ~0 at a force that vanished, its
  // sign changing within microseconds as the joints move) no touchdown came and the tip
  // sank 0.4 m through the ground (campaign run 57's fall, docs/sim.md). Ten times the
  // drift tolerance makes the root start positive; the landing it locates is 1e-8 m deep
  // (3.6e-8 m/s of extra impact speed at 2.7 m/s). A run that starts in flight keeps 0.
  double touchdown_root_depth_m = 0;
  model::Data d;               // workspace
  long rhs_evals = 0, root_evals = 0;

  struct Eval {
    Vec3 a = Vec3::Zero();
    Vec2 f = Vec2::Zero();
    std::array<double, 2> iq{}, tau{}, fric{};
    std::array<double, 2> iq_demand{};  ///< before the current clamp
    double p_batt = 0, copper = 0, fric_power = 0, contact_power = 0;
    double slide_normal_gain = 1;  ///< slide: d(tip normal acceleration)/d f_n on the cone's edge
    Vec2 tip = Vec2::Zero(), tip_v = Vec2::Zero();
    double knee_z = 0;
  };

  Impl(const model::LegConfig& leg, const SimConfig& c)
      : m(model::Model::from_config(leg, model::ModelOptions{.rotor_inertia_in_mass_matrix = true})),
        cfg(c),
        tick_s(1.0 / c.control_rate_hz) {
    compliant_damping_n_s_per_m = 2.0 * c.contact.compliant.damping_ratio *
                                  std::sqrt(c.contact.compliant.stiffness_n_per_m * m.total_mass_kg);
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
    y = N_VNew_Serial(kNy, ctx);
    abstol = N_VNew_Serial(kNy, ctx);
    double* at = N_VGetArrayPointer(abstol);
    for (int i = 0; i < kNy; ++i) at[i] = i < kEBatt ? cfg.integrator.absolute_tolerance_si : cfg.integrator.energy_absolute_tolerance_j;
    N_VConst(0.0, y);
    adams = create(CV_ADAMS, cfg.integrator.adams_solver == AdamsSolver::kNewton, A_adams, LS_adams, NLS_adams);
    if (cfg.contact.model == ContactModel::kCompliant) {
      SUNNonlinearSolver unused = nullptr;
      bdf = create(CV_BDF, true, A_bdf, LS_bdf, unused);
    }
    mem = adams;
  }

  ~Impl() {
    if (adams) CVodeFree(&adams);
    if (bdf) CVodeFree(&bdf);
    if (LS_adams) SUNLinSolFree(LS_adams);
    if (LS_bdf) SUNLinSolFree(LS_bdf);
    if (A_adams) SUNMatDestroy(A_adams);
    if (A_bdf) SUNMatDestroy(A_bdf);
    if (NLS_adams) SUNNonlinSolFree(NLS_adams);
    if (y) N_VDestroy(y);
    if (abstol) N_VDestroy(abstol);
    if (ctx) SUNContext_Free(&ctx);
  }

  static void check(int flag, const char* what) {
    if (flag < 0) throw std::runtime_error(std::string("CVODE setup failed: ") + what);
  }

  static void error_handler(int, const char* module, const char* function, char* msg, void* user) {
    auto* self = static_cast<Impl*>(user);
    self->last_error = std::string(module) + "." + function + ": " + msg;
  }

  void* create(int lmm, bool newton, SUNMatrix& A, SUNLinearSolver& LS, SUNNonlinearSolver& NLS) {
    void* cv = CVodeCreate(lmm, ctx);
    if (!cv) throw std::runtime_error("CVodeCreate failed");
    check(CVodeInit(cv, &Impl::rhs, 0.0, y), "CVodeInit");
    check(CVodeSVtolerances(cv, cfg.integrator.relative_tolerance, abstol), "CVodeSVtolerances");
    check(CVodeSetUserData(cv, this), "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(cv, &Impl::error_handler, this), "CVodeSetErrHandlerFn");
    check(CVodeRootInit(cv, kNumRoots, &Impl::roots), "CVodeRootInit");
    check(CVodeSetNoInactiveRootWarn(cv), "CVodeSetNoInactiveRootWarn");
    check(CVodeSetMaxOrd(cv, lmm == CV_ADAMS ? cfg.integrator.adams_max_order : cfg.integrator.bdf_max_order),
          "CVodeSetMaxOrd");
    check(CVodeSetMaxHnilWarns(cv, -1), "CVodeSetMaxHnilWarns");
    if (newton) {
      A = SUNDenseMatrix(kNy, kNy, ctx);
      LS = SUNLinSol_Dense(y, A, ctx);
      check(CVodeSetLinearSolver(cv, LS, A), "CVodeSetLinearSolver");
    } else {
      NLS = SUNNonlinSol_FixedPoint(y, 0, ctx);
      check(CVodeSetNonlinearSolver(cv, NLS), "CVodeSetNonlinearSolver");
    }
    return cv;
  }

  // ---- dynamics -------------------------------------------------------------
  void drive(const Vec3& q, const Vec3& v, Eval& e) const {
    for (int j = 0; j < 2; ++j) {
      const DriveCommand& c = cmd[j];
      const model::ActuatorConfig& act = m.config.actuators[j];
      const double qj = q[j + 1], vj = v[j + 1];
      const double tau_cmd = c.kp_nm_per_rad * (c.position_rad - qj) + c.kd_nm_s_per_rad * (c.velocity_rad_per_s - vj) +
                             c.torque_ff_nm;
      // The drive turns the commanded link torque into i_q by Kt and the gear alone
      // (it knows no friction): current_for_torque at zero speed and acceleration.
      e.iq_demand[j] = model::current_for_torque(m, j, tau_cmd, 0.0, 0.0);
      const double iq = model::clamp_current(m, j, e.iq_demand[j]);
      e.iq[j] = iq;
      e.tau[j] = model::torque_for_current(m, j, iq, vj, 0.0);  // Kt i_q / eta - friction
      e.fric[j] = model::friction_torque(act, vj);
      e.p_batt += model::battery_power_w(act, iq, 0.0, vj);  // inductive term dropped (paper)
      e.copper += model::copper_loss_w(act, iq);
      e.fric_power += e.fric[j] * vj;
    }
  }

  void evaluate(const double* Y, Eval& e) {
    const Vec3 q(Y[kQ], Y[kQ + 1], Y[kQ + 2]);
    const Vec3 v(Y[kV], Y[kV + 1], Y[kV + 2]);
    e = Eval{};
    drive(q, v, e);
    const Vec3 tau(0.0, e.tau[0], e.tau[1]);
    const double mu = m.config.friction_coefficient;
    switch (phase) {
      case Phase::kFlight:
        model::forward_dynamics_flight<double>(m, q, v, tau, d);
        e.a = d.a;
        break;
      case Phase::kStick:
        model::forward_dynamics_stance<double>(m, q, v, tau, d);
        e.a = d.a;
        e.f = d.contact_force;
        break;
      case Phase::kSlide:
        model::forward_dynamics_sliding<double>(m, q, v, tau, mu, slide_sigma, d);
        e.a = d.a;
        e.f = d.contact_force;
        e.slide_normal_gain = d.tip_inverse_inertia.row(1).dot(Vec2(-slide_sigma * mu, 1.0));
        break;
      case Phase::kClamped: {
        // The base held on the guide (a_z = 0): the joint rows of B a + h = tau alone;
        // the guide's row is the clamp force, which does no work (v_z = 0).
        model::compute_dynamics_terms<double>(m, q, v, d);
        const Vec2 joint_rhs(tau[1] - d.h[1], tau[2] - d.h[2]);
        const Vec2 a_joints = d.B.block<2, 2>(1, 1).ldlt().solve(joint_rhs);
        e.a = Vec3(0.0, a_joints[0], a_joints[1]);
        break;
      }
      case Phase::kCompliant: {
        model::forward_kinematics<double>(m, q, v, d.kin);
        const Vec2 tip_v = d.kin.J_tip * v;
        const auto& cc = cfg.contact.compliant;
        const double pen = cfg.ground_height_m - d.kin.tip.y();
        const double fn = std::max(0.0, cc.stiffness_n_per_m * pen - compliant_damping_n_s_per_m * tip_v.y());
        e.f = Vec2(-mu * fn * std::tanh(tip_v.x() / cc.friction_regularisation_velocity_mps), fn);
        const Vec3 tau_c = tau + d.kin.J_tip.transpose() * e.f;
        model::forward_dynamics_flight<double>(m, q, v, tau_c, d);
        e.a = d.a;
        break;
      }
    }
    e.tip = d.kin.tip;
    e.tip_v = d.kin.J_tip * v;
    e.knee_z = d.kin.knee.y();
    e.contact_power = e.f.dot(e.tip_v);
  }

  static int rhs(sunrealtype, N_Vector yv, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    const double* Y = N_VGetArrayPointer(yv);
    double* D = N_VGetArrayPointer(ydot);
    Eval e;
    self->evaluate(Y, e);
    ++self->rhs_evals;
    for (int i = 0; i < 3; ++i) {
      D[kQ + i] = Y[kV + i];
      D[kV + i] = e.a[i];
    }
    D[kEBatt] = e.p_batt;
    D[kERegen] = std::max(0.0, e.p_batt);
    D[kECopper] = e.copper;
    D[kEFric] = e.fric_power;
    D[kEContact] = e.contact_power;
    return std::isfinite(e.a.sum()) ? 0 : 1;  // recoverable: CVODE retries a smaller step
  }

  void root_values(const double* Y, double* g) {
    Eval e;
    evaluate(Y, e);
    const double mu = m.config.friction_coefficient;
    for (int i = 0; i < kNumRoots; ++i) g[i] = 1.0;
    switch (phase) {
      case Phase::kFlight:
        g[kRootPrimary] = e.tip.y() - cfg.ground_height_m + touchdown_root_depth_m;
        break;
      case Phase::kCompliant:
        g[kRootPrimary] = e.tip.y() - cfg.ground_height_m;
        break;
      case Phase::kStick:
        g[kRootPrimary] = e.f.y();
        g[kRootSecond] = mu * e.f.y() - e.f.x();
        g[kRootThird] = mu * e.f.y() + e.f.x();
        break;
      case Phase::kSlide:
        g[kRootPrimary] = e.f.y();
        g[kRootSecond] = e.tip_v.x();
        g[kRootThird] = e.slide_normal_gain;  // Painlevé: sliding loses its consistency at 0
        break;
      case Phase::kClamped: break;  // the tip is out of reach of the ground (checked at the start)
    }
    const auto& jh = m.config.joints[0];
    const auto& jk = m.config.joints[1];
    g[kRootHipMax] = Y[kQ + 1] - jh.position_max_rad;
    g[kRootHipMin] = Y[kQ + 1] - jh.position_min_rad;
    g[kRootKneeMax] = Y[kQ + 2] - jk.position_max_rad;
    g[kRootKneeMin] = Y[kQ + 2] - jk.position_min_rad;
    g[kRootKnee] = e.knee_z - cfg.ground_height_m;
    g[kRootHip] = Y[kQ] - cfg.ground_height_m;
    g[kRootGuide] = Y[kQ] - cfg.guide_lower_end_hip_height_m;
    g[kRootCurrentHip] = std::abs(e.iq_demand[0]) - model::current_limit_a(m, 0);
    g[kRootCurrentKnee] = std::abs(e.iq_demand[1]) - model::current_limit_a(m, 1);
  }

  static int roots(sunrealtype, N_Vector yv, sunrealtype* g, void* user) {
    auto* self = static_cast<Impl*>(user);
    ++self->root_evals;
    self->root_values(N_VGetArrayPointer(yv), g);
    return 0;
  }

  void set_root_directions() {
    int dir[kNumRoots] = {-1, 0, 0, +1, -1, +1, -1, -1, -1, -1, 0, 0};
    switch (phase) {
      case Phase::kFlight: break;
      case Phase::kStick: dir[kRootSecond] = -1; dir[kRootThird] = -1; break;
      // Sliding ends when the tangential velocity returns through zero: only that
      // direction, so the ~1e-17 m/s left at a slip's start cannot re-trigger.
      case Phase::kSlide:
        dir[kRootSecond] = slide_sigma > 0 ? -1 : +1;
        dir[kRootThird] = -1;
        break;
      case Phase::kCompliant: dir[kRootPrimary] = +1; break;
      case Phase::kClamped: break;
    }
    check(CVodeSetRootDirection(mem, dir), "CVodeSetRootDirection");
  }

  /// Restarts the integrator at t from y, on the method the phase wants.
  void reinit(double t, double t_stop, IntegratorStats& stats) {
    mem = (phase == Phase::kCompliant && bdf) ? bdf : adams;
    check(CVodeReInit(mem, t, y), "CVodeReInit");
    set_root_directions();
    check(CVodeSetStopTime(mem, t_stop), "CVodeSetStopTime");
    ++stats.reinits;
  }

  LegState state() const {
    const double* Y = N_VGetArrayPointer(y);
    LegState s;
    s.q = Vec3(Y[kQ], Y[kQ + 1], Y[kQ + 2]);
    s.v = Vec3(Y[kV], Y[kV + 1], Y[kV + 2]);
    return s;
  }
  void set_state(const LegState& s) {
    double* Y = N_VGetArrayPointer(y);
    for (int i = 0; i < 3; ++i) {
      Y[kQ + i] = s.q[i];
      Y[kV + i] = s.v[i];
    }
  }

  EnergyLedger ledger(const EnergyLedger& discrete) const {
    const double* Y = N_VGetArrayPointer(y);
    EnergyLedger l = discrete;
    l.battery_net_j = Y[kEBatt];
    l.regen_j = Y[kERegen];
    l.copper_j = Y[kECopper];
    l.friction_j = Y[kEFric];
    l.contact_work_j = Y[kEContact];
    return l;
  }

  /// Projects the state onto the stance constraints (stick: tip at the anchor, tip
  /// velocity zero; slide: normal components only) in the metric of B, which is the
  /// impulsive (physically consistent) correction. Returns the mechanical energy removed.
  double project(LegState& s) const {
    const double e0 = mechanical_energy(m, s);
    model::Data w;
    for (int it = 0; it < 3; ++it) {
      model::compute_dynamics_terms<double>(m, s.q, Vec3::Zero(), w);
      if (phase == Phase::kStick) {
        const Vec2 err = w.kin.tip - anchor;
        const Eigen::Matrix<double, 3, 2> BiJt = w.B.llt().solve(w.kin.J_tip.transpose());
        s.q -= BiJt * (w.kin.J_tip * BiJt).inverse() * err;
      } else {
        const double err = w.kin.tip.y() - cfg.ground_height_m;
        const Vec3 BiJt = w.B.llt().solve(w.kin.J_tip.row(1).transpose());
        s.q -= BiJt * (err / w.kin.J_tip.row(1).dot(BiJt));
      }
    }
    model::compute_dynamics_terms<double>(m, s.q, Vec3::Zero(), w);
    if (phase == Phase::kStick) {
      const Eigen::Matrix<double, 3, 2> BiJt = w.B.llt().solve(w.kin.J_tip.transpose());
      s.v -= BiJt * (w.kin.J_tip * BiJt).inverse() * (w.kin.J_tip * s.v);
    } else {
      const Vec3 BiJt = w.B.llt().solve(w.kin.J_tip.row(1).transpose());
      s.v -= BiJt * (w.kin.J_tip.row(1).dot(s.v) / w.kin.J_tip.row(1).dot(BiJt));
    }
    return e0 - mechanical_energy(m, s);
  }

  double liftoff_root_depth_m() const { return 10.0 * cfg.contact.projection_position_tolerance_m; }

  bool drift_exceeds() const {
    if (phase != Phase::kStick && phase != Phase::kSlide) return false;
    const LegState s = state();
    model::Kinematics k;
    model::forward_kinematics<double>(m, s.q, s.v, k);
    const Vec2 tv = k.J_tip * s.v;
    const double pt = cfg.contact.projection_position_tolerance_m, vt = cfg.contact.projection_velocity_tolerance_mps;
    if (std::abs(k.tip.y() - cfg.ground_height_m) > pt || std::abs(tv.y()) > vt) return true;
    if (phase == Phase::kStick && (std::abs(k.tip.x() - anchor.x()) > pt || std::abs(tv.x()) > vt)) return true;
    return false;
  }

  /// The normal gain of sliding with direction `sigma` from state st: the tip's normal
  /// acceleration per unit f_n with f = f_n (-sigma mu, 1). At or below zero sliding has
  /// no consistent contact force (Painlevé's paradox).
  double slide_normal_gain(const LegState& st, double sigma) const {
    model::Data w;
    model::forward_dynamics_flight<double>(m, st.q, st.v, Vec3::Zero(), w);
    return w.tip_inverse_inertia.row(1).dot(Vec2(-sigma * m.config.friction_coefficient, 1.0));
  }

  /// The consistent contact mode of a tip on the ground with zero normal velocity, at
  /// acceleration level (Coulomb's law as a complementarity problem for one point):
  /// free if the tip's free normal acceleration is >= 0 (the ground need not push);
  /// else, with the tip at rest tangentially, stick if the sticking force is inside the
  /// cone, else the slide whose tangential acceleration agrees with its direction; with
  /// the tip sliding (direction `sigma`), that slide. kJam when no mode is consistent
  /// (Painleve: a slide whose normal gain is <= 0). For mu |G_xn| < G_nn (G = J B^-1 J^T)
  /// exactly one mode is consistent (free and stick together would need c <= mu |b|),
  /// so the order of the checks only matters in the Painleve case.
  ContactMode contact_mode(const LegState& st, bool tangential_rest, double sigma) const {
    Eval e;
    drive(st.q, st.v, e);
    model::Data w;
    model::forward_dynamics_flight<double>(m, st.q, st.v, Vec3(0.0, e.tau[0], e.tau[1]), w);
    const Vec2 a_tip = w.kin.J_tip * w.a + w.kin.Jdot_v_tip;  // with no ground force
    const model::Mat2& G = w.tip_inverse_inertia;
    if (a_tip.y() >= 0.0) return ContactMode::kFree;
    const double mu = m.config.friction_coefficient;
    auto slide_consistent = [&](double sg) {  // f = f_n (-sg mu, 1), f_n = -a_n / gain > 0
      const Vec2 dir(-sg * mu, 1.0);
      const double gain = G.row(1).dot(dir);
      if (!(gain > 0.0)) return false;
      const double f_n = -a_tip.y() / gain;
      return !tangential_rest || sg * (a_tip.x() + G.row(0).dot(dir) * f_n) > 0.0;
    };
    if (!tangential_rest) return slide_consistent(sigma) ? ContactMode::kSlide : ContactMode::kJam;
    const Vec2 f_stick = -G.inverse() * a_tip;
    if (f_stick.y() >= 0.0 && std::abs(f_stick.x()) <= mu * f_stick.y()) return ContactMode::kStick;
    if (slide_consistent(-1.0)) return ContactMode::kSlideNegative;
    if (slide_consistent(1.0)) return ContactMode::kSlidePositive;
    return ContactMode::kJam;
  }

  model::ImpactResult impact(const LegState& s) const {
    switch (cfg.contact.impact_map) {
      case ImpactMap::kCoulomb: return model::impact_coulomb(m, s.q, s.v, m.config.friction_coefficient);
      case ImpactMap::kSticking: return model::impact_sticking(m, s.q, s.v);
      case ImpactMap::kVerticalImpulse: return model::impact_vertical_impulse(m, s.q, s.v);
    }
    return {};
  }
};

LegSimulator::LegSimulator(const model::LegConfig& leg, const SimConfig& config)
    : impl_(std::make_unique<Impl>(leg, config)) {}
LegSimulator::~LegSimulator() = default;
const model::Model& LegSimulator::model() const { return impl_->m; }
const SimConfig& LegSimulator::config() const { return impl_->cfg; }

RunResult LegSimulator::run(const LegState& initial, Controller& controller, double duration_s,
                            const RunOptions& options) {
  Impl& s = *impl_;
  const model::Model& m = s.m;
  RunResult r;
  EnergyLedger discrete;  // impact and projection losses (not ODE states)
  s.rhs_evals = s.root_evals = 0;
  N_VConst(0.0, s.y);
  s.touchdown_root_depth_m = 0;
  s.set_state(initial);
  s.cmd = JointCommands{};
  s.mem = s.adams;
  if (options.record_log) r.log.reserve(static_cast<std::size_t>(duration_s * s.cfg.control_rate_hz) + 64);

  // Initial phase from the tip height.
  if (options.base_clamped) {
    // The tip must be out of the ground's reach for any joint angles: the hip higher
    // than the straight leg (the clamped phase watches no contact).
    if (!(initial.q[0] - s.cfg.ground_height_m > m.leg_length_m()))
      throw std::invalid_argument("base_clamped run: the hip must be more than the leg length (" +
                                  std::to_string(m.leg_length_m()) + " m) above the ground, got " +
                                  std::to_string(initial.q[0] - s.cfg.ground_height_m) + " m");
    s.phase = Phase::kClamped;
    LegState st = initial;
    st.v[0] = 0.0;
    s.set_state(st);
  } else {
    model::Kinematics k;
    model::forward_kinematics<double>(m, initial.q, initial.v, k);
    if (k.tip.y() > s.cfg.ground_height_m) {
      s.phase = Phase::kFlight;
    } else if (s.cfg.contact.model == ContactModel::kCompliant) {
      s.phase = Phase::kCompliant;
    } else {
      s.phase = Phase::kStick;
      s.anchor = Vec2(k.tip.x(), s.cfg.ground_height_m);
      LegState st = initial;
      discrete.projection_loss_j += s.project(st);
      s.set_state(st);
    }
  }
  r.initial_mechanical_energy_j = mechanical_energy(m, initial);

  SensorModel sensors(s.cfg.sensors, s.tick_s);
  {
    const LegState st = s.state();
    sensors.reset({st.q[1], st.q[2]});
  }
  SensorReadings readings;
  Impl::Eval e;

  auto make_row = [&](double t, int event_index) {
    if (!options.record_log) return;
    Impl::Eval ev;
    s.evaluate(N_VGetArrayPointer(s.y), ev);
    LogRow row;
    row.time_s = t;
    row.phase = s.phase;
    const LegState st = s.state();
    row.q = st.q;
    row.v = st.v;
    row.command = s.cmd;
    row.iq_a = ev.iq;
    row.joint_torque_nm = ev.tau;
    row.measured_q_rad = readings.position_rad;
    row.measured_v_rad_per_s = readings.velocity_rad_per_s;
    row.measured_iq_a = readings.current_a;
    row.contact_force_n = ev.f;
    row.tip_m = ev.tip;
    row.battery_power_w = ev.p_batt;
    const model::BusState bus = model::bus_state(m.config.battery, ev.p_batt);
    row.bus_voltage_v = bus.voltage_v;
    row.bus_current_a = bus.current_a;
    row.mechanical_energy_j = mechanical_energy(m, st);
    row.energy = s.ledger(discrete);
    row.event = event_index;
    r.log.push_back(row);
  };

  auto read_sensors = [&](double t) {
    s.evaluate(N_VGetArrayPointer(s.y), e);
    const LegState st = s.state();
    const double bus_v = model::bus_state(m.config.battery, e.p_batt).voltage_v;
    readings = sensors.read(t, {st.q[1], st.q[2]}, e.iq, bus_v);
  };

  auto add_event = [&](double t, EventKind kind, Phase before, const LegState& st) -> Event& {
    Event ev;
    ev.time_s = t;
    ev.kind = kind;
    ev.phase_before = before;
    ev.phase_after = s.phase;
    ev.q = st.q;
    ev.v_minus = st.v;
    ev.v_plus = st.v;
    r.events.push_back(ev);
    return r.events.back();
  };

  // Painlevé jam: sliding in the direction the forces ask for has no consistent
  // contact force (normal gain <= 0). As model::impact_coulomb does for an impact jam,
  // the contact sticks: the sticking impulse stops the tip (zero when it is already
  // still), the loss goes to the ledger, and the stick phase holds the tip.
  auto jam = [&](double t, Phase before) {
    const LegState st = s.state();
    const model::ImpactResult ir = model::impact_sticking(m, st.q, st.v);
    LegState post = st;
    post.v = ir.v_plus;
    s.set_state(post);
    discrete.impact_loss_j += ir.energy_lost_j;
    model::Kinematics k;
    model::forward_kinematics<double>(m, post.q, post.v, k);
    s.phase = Phase::kStick;
    s.anchor = Vec2(k.tip.x(), s.cfg.ground_height_m);
    Event& ev = add_event(t, EventKind::kJam, before, st);
    ev.v_plus = ir.v_plus;
    ev.impulse_ns = ir.impulse_ns;
    ev.energy_lost_j = ir.energy_lost_j;
  };
  // Enters sliding with direction sigma, or jams (see above); true when sliding.
  auto slide_or_jam = [&](double t, double sigma, Phase before, EventKind kind) {
    if (s.slide_normal_gain(s.state(), sigma) > 0.0) {
      s.slide_sigma = sigma;
      s.phase = Phase::kSlide;
      add_event(t, kind, before, s.state());
      return true;
    }
    jam(t, before);
    return false;
  };

  // Makes the contact phase consistent with its forces (Impl::contact_mode): after a
  // touchdown's impact map, a slide's stop, a slip or a jam, and after every tick's
  // command (the contact force jumps with it, and roots only see sign changes inside a
  // segment). A change is an event: lift-off, a slide (of kind `slide_kind`) or a jam.
  // Lifting off only where the free tip accelerates away (not wherever the sticking
  // force would pull) is what keeps a touchdown from being followed by a lift-off and
  // a new touchdown at the same instant, over and over (Zeno).
  auto resolve_contact = [&](double t, Phase before, EventKind slide_kind) {
    for (int pass = 0; pass < 2; ++pass) {
      if (s.phase != Phase::kStick && s.phase != Phase::kSlide) return;
      const bool at_rest = s.phase == Phase::kStick;
      const ContactMode mode = s.contact_mode(s.state(), at_rest, s.slide_sigma);
      switch (mode) {
        case ContactMode::kFree:
          s.phase = Phase::kFlight;
          s.touchdown_root_depth_m = s.liftoff_root_depth_m();
          add_event(t, EventKind::kLiftoff, before, s.state());
          return;
        case ContactMode::kStick:
        case ContactMode::kSlide: return;  // consistent as it is
        case ContactMode::kSlideNegative:
        case ContactMode::kSlidePositive:
          s.slide_sigma = mode == ContactMode::kSlideNegative ? -1.0 : 1.0;
          s.phase = Phase::kSlide;
          add_event(t, slide_kind, before, s.state());
          return;
        case ContactMode::kJam:
          // At rest with no consistent mode the tip stays stuck (the tangential impulse
          // that a jam is holds it); a slide with none is stopped, then resolved at rest.
          if (at_rest) return;
          jam(t, before);
          before = Phase::kStick;
          break;
      }
    }
  };

  // Handles the roots CVODE found at t; returns false when the run must end.
  auto handle_roots = [&](double t) -> bool {
    int found[kNumRoots] = {};
    CVodeGetRootInfo(s.mem, found);
    // The current clamp engaging or releasing is a kink of the right-hand side, not
    // an event of the leg: the caller restarts the integrator there, nothing else.
    if (found[kRootCurrentHip] != 0 || found[kRootCurrentKnee] != 0) ++r.stats.current_limit_switches;
    bool any_event = false;
    for (int i = 0; i < kRootCurrentHip; ++i) any_event |= found[i] != 0;
    if (!any_event) return true;
    const LegState st = s.state();
    const int n_events_before = static_cast<int>(r.events.size());
    make_row(t, n_events_before);
    // Run-ending contacts first.
    const struct {
      int root;
      EventKind kind;
      Termination term;
    } ends[] = {{kRootKnee, EventKind::kKneeGround, Termination::kKneeGround},
                {kRootHip, EventKind::kHipGround, Termination::kHipGround},
                {kRootGuide, EventKind::kGuideEnd, Termination::kGuideEnd}};
    for (const auto& en : ends) {
      if (found[en.root] != 0) {
        add_event(t, en.kind, s.phase, st);
        r.termination = en.term;
        return false;
      }
    }
    const int stops[4] = {kRootHipMax, kRootHipMin, kRootKneeMax, kRootKneeMin};
    for (int i = 0; i < 4; ++i) {
      if (found[stops[i]] != 0) {
        Event& ev = add_event(t, EventKind::kEndStop, s.phase, st);
        ev.joint = i / 2;
        ++r.end_stop_hits;
      }
    }
    bool changed = false;
    const Phase before = s.phase;
    if (found[kRootPrimary] != 0) {
      changed = true;
      switch (s.phase) {
        case Phase::kFlight:
          if (s.cfg.contact.model == ContactModel::kCompliant) {
            s.phase = Phase::kCompliant;
            add_event(t, EventKind::kContactStart, before, st);
          } else {
            model::Kinematics k_minus;
            model::forward_kinematics<double>(m, st.q, st.v, k_minus);
            if (!((k_minus.J_tip * st.v).y() < 0.0)) {
              // The tip touches the ground without approaching it (a grazing root at a
              // lift-off point, where tip height, normal speed and acceleration are all
              // ~0): no impact, the flight goes on. Applying the impact map here would
              // stop a sliding tip with a tangential impulse out of nothing, and lift it
              // off again at once, over and over.
              changed = false;
              ++r.stats.grazing_touches;
              break;
            }
            const model::ImpactResult ir = s.impact(st);
            LegState post = st;
            post.v = ir.v_plus;
            s.set_state(post);
            discrete.impact_loss_j += ir.energy_lost_j;
            model::Kinematics k;
            model::forward_kinematics<double>(m, post.q, post.v, k);
            const double vt = (k.J_tip * post.v).x();
            if (ir.sliding && vt != 0.0) {
              s.phase = Phase::kSlide;
              s.slide_sigma = vt > 0 ? 1.0 : -1.0;
            } else {
              s.phase = Phase::kStick;
              s.anchor = Vec2(k.tip.x(), s.cfg.ground_height_m);
            }
            Event& ev = add_event(t, EventKind::kTouchdown, before, st);
            ev.v_plus = ir.v_plus;
            ev.impulse_ns = ir.impulse_ns;
            ev.energy_lost_j = ir.energy_lost_j;
            ev.sliding = ir.sliding;
            resolve_contact(t, s.phase, EventKind::kSlip);  // a Painleve slide jams there
          }
          break;
        case Phase::kCompliant:
          s.phase = Phase::kFlight;
          add_event(t, EventKind::kContactEnd, before, st);
          break;
        case Phase::kStick:
        case Phase::kSlide:
          s.phase = Phase::kFlight;
          s.touchdown_root_depth_m = s.liftoff_root_depth_m();
          add_event(t, EventKind::kLiftoff, before, st);
          break;
        case Phase::kClamped: break;  // its primary root is constant (never found)
      }
    } else if (s.phase == Phase::kStick && (found[kRootSecond] != 0 || found[kRootThird] != 0)) {
      changed = true;
      // mu fn - ft = 0: the ground pushes +x at the cone's limit, the tip slides -x.
      slide_or_jam(t, found[kRootSecond] != 0 ? -1.0 : 1.0, before, EventKind::kSlip);
      resolve_contact(t, s.phase, EventKind::kSlip);
    } else if (s.phase == Phase::kSlide && found[kRootThird] != 0) {
      changed = true;
      jam(t, before);  // the slide's normal gain reached zero: Painlevé
      resolve_contact(t, Phase::kStick, EventKind::kSlip);
    } else if (s.phase == Phase::kSlide && found[kRootSecond] != 0) {
      changed = true;
      // The sliding velocity is zero: stick if the cone holds the sticking force.
      model::Kinematics k;
      model::forward_kinematics<double>(m, st.q, st.v, k);
      s.phase = Phase::kStick;
      s.anchor = Vec2(k.tip.x(), s.cfg.ground_height_m);
      LegState p = st;
      discrete.projection_loss_j += s.project(p);
      s.set_state(p);
      // Stick if the cone holds the sticking force, else slide back (or lift off).
      const std::size_t n_events = r.events.size();
      resolve_contact(t, before, EventKind::kSlideReversal);
      if (s.phase == Phase::kStick && r.events.size() == n_events) add_event(t, EventKind::kStick, before, p);
    }
    if (changed) make_row(t, n_events_before);
    // A root that made no event (a grazing touch) leaves no row naming an event: the
    // row made above would name the next event still to come.
    if (options.record_log && static_cast<int>(r.events.size()) == n_events_before) r.log.pop_back();
    if (static_cast<int>(r.events.size()) > s.cfg.max_events) {
      r.termination = Termination::kTooManyEvents;
      return false;
    }
    return true;
  };

  // Tick 0: first readings (drives idle), first command.
  read_sensors(0.0);
  controller.observe_events(r.events);
  s.cmd = controller.step(readings);
  resolve_contact(0.0, s.phase, EventKind::kSlip);  // the first command may already lift or slide the tip
  make_row(0.0, -1);
  double t = 0.0;
  long tick = 0;
  const long n_ticks = static_cast<long>(std::llround(duration_s * s.cfg.control_rate_hz));
  double settle_time = 0;
  s.reinit(0.0, 1.0 / s.cfg.control_rate_hz, r.stats);
  bool running = n_ticks > 0;
  auto track = [&]() {
    Impl::Eval ev;
    s.evaluate(N_VGetArrayPointer(s.y), ev);
    r.peak_normal_force_n = std::max(r.peak_normal_force_n, ev.f.y());
    r.max_abs_iq_a = std::max({r.max_abs_iq_a, std::abs(ev.iq[0]), std::abs(ev.iq[1])});
  };
  track();
  while (running) {
    const double t_next = static_cast<double>(tick + 1) / s.cfg.control_rate_hz;
    long steps = 0;
    while (true) {
      // Landing exactly on an event at the tick (to below a femtosecond) counts as the tick.
      if (t_next - t <= 1e-15 * std::max(1.0, t_next)) break;
      const int flag = CVode(s.mem, t_next, s.y, &t, CV_ONE_STEP);
      if (flag < 0) {
        r.termination = Termination::kIntegratorFailure;
        r.message = s.last_error.empty() ? "CVode failed with flag " + std::to_string(flag) : s.last_error;
        running = false;
        break;
      }
      track();
      ++r.stats.steps;
      if (++steps > s.cfg.integrator.max_steps_per_tick) {
        r.termination = Termination::kIntegratorFailure;
        r.message = "more than max_steps_per_tick steps in one tick at t = " + std::to_string(t);
        running = false;
        break;
      }
      if (flag == CV_ROOT_RETURN) {
        if (!handle_roots(t)) {
          running = false;
          break;
        }
        s.reinit(t, t_next, r.stats);
        continue;
      }
      if (flag == CV_TSTOP_RETURN || t >= t_next) break;
    }
    if (!running) break;
    t = t_next;
    ++tick;
    bool restart = false;
    if (s.drift_exceeds()) {
      LegState st = s.state();
      discrete.projection_loss_j += s.project(st);
      s.set_state(st);
      ++r.stats.projections;
      restart = true;
    }
    read_sensors(t);
    controller.observe_events(r.events);
    const JointCommands next = controller.step(readings);
    if (!(next == s.cmd)) restart = true;  // the right-hand side jumps: restart the multistep method
    s.cmd = next;
    // The new command makes the contact force jump at the tick, which no root can see
    // (roots find sign changes inside a segment): a stance whose normal force now pulls
    // lifts off here, a stick now outside the cone slips.
    const std::size_t events_before_command = r.events.size();
    resolve_contact(t, s.phase, EventKind::kSlip);
    if (r.events.size() != events_before_command) restart = true;
    make_row(t, -1);
    const LegState st = s.state();
    if (s.phase == Phase::kStick && st.v.cwiseAbs().maxCoeff() < s.cfg.settle_velocity_threshold_si)
      settle_time += s.tick_s;
    else
      settle_time = 0;
    r.settled = settle_time >= s.cfg.settle_duration_s - 1e-12;
    if (tick >= n_ticks) {
      r.termination = Termination::kDuration;
      break;
    }
    if (r.settled && options.stop_when_settled) {
      r.termination = Termination::kSettled;
      break;
    }
    if (controller.finished()) {
      r.termination = Termination::kControllerFinished;
      break;
    }
    if (restart) {
      s.reinit(t, static_cast<double>(tick + 1) / s.cfg.control_rate_hz, r.stats);
    } else {
      Impl::check(CVodeSetStopTime(s.mem, static_cast<double>(tick + 1) / s.cfg.control_rate_hz), "CVodeSetStopTime");
    }
  }
  if (r.termination != Termination::kIntegratorFailure && options.record_log && (r.log.empty() || r.log.back().time_s != t))
    make_row(t, -1);
  r.stats.rhs_evals = s.rhs_evals;
  r.stats.root_evals = s.root_evals;
  r.end_time_s = t;
  r.final_state = s.state();
  r.final_phase = s.phase;
  r.energy = s.ledger(discrete);
  r.final_mechanical_energy_j = mechanical_energy(m, r.final_state);
  return r;
}

void write_csv(std::ostream& out, const RunResult& r) {
  out << "time_s,phase,z_base_m,q_hip_rad,q_knee_rad,v_base_mps,v_hip_rad_per_s,v_knee_rad_per_s";
  for (const char* j : {"hip", "knee"})
    out << ",cmd_" << j << "_position_rad,cmd_" << j << "_velocity_rad_per_s,cmd_" << j << "_kp_nm_per_rad,cmd_" << j
        << "_kd_nm_s_per_rad,cmd_" << j << "_torque_ff_nm";
  out << ",iq_hip_a,iq_knee_a,tau_hip_nm,tau_knee_nm"
         ",meas_q_hip_rad,meas_q_knee_rad,meas_v_hip_rad_per_s,meas_v_knee_rad_per_s,meas_iq_hip_a,meas_iq_knee_a"
         ",contact_fx_n,contact_fz_n,tip_x_m,tip_z_m,battery_power_w,bus_voltage_v,bus_current_a,mechanical_energy_j"
         ",battery_net_energy_j,regen_energy_j,copper_loss_j,friction_loss_j,contact_work_j,impact_loss_j"
         ",projection_loss_j,event\n";
  char buf[32];
  auto num = [&](double x) {
    std::snprintf(buf, sizeof buf, ",%.17g", x);
    out << buf;
  };
  for (const LogRow& w : r.log) {
    std::snprintf(buf, sizeof buf, "%.17g", w.time_s);
    out << buf << ',' << static_cast<int>(w.phase);
    for (int i = 0; i < 3; ++i) num(w.q[i]);
    for (int i = 0; i < 3; ++i) num(w.v[i]);
    for (const DriveCommand& c : w.command) {
      num(c.position_rad);
      num(c.velocity_rad_per_s);
      num(c.kp_nm_per_rad);
      num(c.kd_nm_s_per_rad);
      num(c.torque_ff_nm);
    }
    for (double x : w.iq_a) num(x);
    for (double x : w.joint_torque_nm) num(x);
    for (double x : w.measured_q_rad) num(x);
    for (double x : w.measured_v_rad_per_s) num(x);
    for (double x : w.measured_iq_a) num(x);
    num(w.contact_force_n.x());
    num(w.contact_force_n.y());
    num(w.tip_m.x());
    num(w.tip_m.y());
    num(w.battery_power_w);
    num(w.bus_voltage_v);
    num(w.bus_current_a);
    num(w.mechanical_energy_j);
    const EnergyLedger& l = w.energy;
    for (double x : {l.battery_net_j, l.regen_j, l.copper_j, l.friction_j, l.contact_work_j, l.impact_loss_j,
                     l.projection_loss_j})
      num(x);
    out << ',' << w.event << '\n';
  }
}

}  // namespace springbok::sim
