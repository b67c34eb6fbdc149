#include "springbok/solver/sqp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "restoration_nlp.hpp"

namespace springbok::solver {

const char* to_string(SqpStatus s) {
  switch (s) {
    case SqpStatus::converged: return "converged";
    case SqpStatus::acceptable: return "acceptable";
    case SqpStatus::infeasible: return "infeasible";
    case SqpStatus::iteration_limit: return "iteration_limit";
    case SqpStatus::numerical_failure: return "numerical_failure";
    case SqpStatus::invalid_problem: return "invalid_problem";
  }
  return "?";
}

namespace {

// Filter line-search constants (Waechter & Biegler 2006, Ipopt's defaults).
constexpr double kGammaTheta = 1e-5, kGammaPhi = 1e-5, kSwitchDelta = 1.0, kSwitchSTheta = 1.1, kSwitchSPhi = 2.3,
                 kArmijoEta = 1e-4, kGammaAlpha = 0.05;
// Inertia correction (Ipopt's defaults).
constexpr double kActiveBoundTolerance = 1e-7, kActiveMultiplier = 1e-6;
// Weights of the inertia test: fixed variables (for backends that relax them) and
// strongly active constraints are held by a penalty far above any curvature of the
// scaled problems (|H| <~ 1e3); nearly active ones get Ipopt's barrier weight
// |multiplier| / slack, capped there. A bound counts as nearly active within 1e-3
// (relative) only: the QP step lands on its bounds exactly, so a larger bound slack
// means the step was cut or the bound released (weighting those too sent the
// pendulum swing-up N = 100 to another local optimum). Inequality rows count at any
// slack: the linearisation error leaves a row the QP held at a slack of O(|d|^2).
constexpr double kFixedWeight = 1e8, kHeldWeight = 1e5, kNearlyActiveBound = 1e-3;

// Ipopt's barrier weight of a bound or row at `value` with multiplier `mult` (> 0 at
// the upper side): |mult| / slack on the multiplier's side, kHeldWeight when active,
// 0 beyond `near` (relative slack).
double curvature_weight(double value, double lo, double hi, double mult, double near) {
  if (std::abs(mult) <= kActiveMultiplier) return 0.0;
  const double bound = mult > 0.0 ? hi : lo;
  if (!is_finite_bound(bound)) return 0.0;
  const double slack = std::abs(bound - value);
  if (slack <= kActiveBoundTolerance * (1.0 + std::abs(value))) return kHeldWeight;
  if (slack > near * (1.0 + std::abs(value))) return 0.0;
  return std::min(kHeldWeight, std::abs(mult) / slack);
}
// The restoration phase hands back a point once it has cut the violation by 10% and
// the filter accepts it (Ipopt's rule).
constexpr double kRestorationReduction = 0.9;
// Measured on the OCP suite (QP iterations, cold 16/15/130/126/37/45 for DI 200/1000,
// pendulum 100/200, min-time 100/500): push 0.1 gives 10/9/114/110/32/32; 1e-2 about
// the same; 1e-3 and below start too close to the boundary (pendulum 200: 211).
constexpr double kQpWarmStartPush = 0.1;
constexpr double kQpWarmStartPushMin = 1e-9;  // the QP tolerance's floor
constexpr double kDeltaFirst = 1e-4, kDeltaMin = 1e-20, kDeltaMax = 1e20, kDeltaDecrease = 1.0 / 3.0, kDeltaIncreaseFirst = 100.0,
                 kDeltaIncrease = 8.0;

}  // namespace

SqpSolver::SqpSolver(SqpModel& model, SqpOptions options) : model_(model), options_(options) {
  setup_error_ = model.validation_error();
  n_ = setup_error_.empty() ? model.num_variables() : 0;
  m_ = setup_error_.empty() ? model.num_constraints() : 0;
  for (Eigen::VectorXd* v : {&x_lo_, &x_hi_, &x_, &z_, &grad_, &d_, &x_trial_, &dual_residual_, &qp_d_lo_, &qp_d_hi_, &qp_z_,
                             &watchdog_x_, &watchdog_z_, &watchdog_d_, &watchdog_qp_z_, &result_.x, &result_.z})
    v->setZero(n_);
  for (Eigen::VectorXd* v : {&g_lo_, &g_hi_, &lambda_, &g_, &g_trial_, &g_soc_, &qp_r_lo_, &qp_r_hi_, &jd_, &qp_lambda_,
                             &watchdog_g_, &watchdog_lambda_, &watchdog_qp_lambda_, &result_.lambda})
    v->setZero(m_);
  result_.message.reserve(std::max<std::size_t>(512, setup_error_.size() + 1));
  if (!setup_error_.empty()) return;
  model.bounds(x_lo_, x_hi_, g_lo_, g_hi_);
  fixed_.assign(n_, 0);
  curvature_w_variables_.setZero(n_);
  curvature_w_rows_.setZero(m_);
  for (int i = 0; i < n_; ++i) fixed_[i] = x_lo_[i] == x_hi_[i];
  qp_.setup(n_, m_);
  filter_.reserve(kFilterCapacity);
}

SqpSolver::~SqpSolver() = default;

void SqpSolver::project_to_bounds(Vec x) const { x = x.cwiseMax(x_lo_).cwiseMin(x_hi_); }

double SqpSolver::violation(ConstVec g) const {
  double theta = 0.0;
  for (int i = 0; i < m_; ++i) theta += std::max({0.0, g_lo_[i] - g[i], g[i] - g_hi_[i]});
  return theta;
}

double SqpSolver::max_violation(ConstVec g) const {
  double v = 0.0;
  for (int i = 0; i < m_; ++i) v = std::max({v, g_lo_[i] - g[i], g[i] - g_hi_[i]});
  return v;
}

// Ipopt's optimality error: dual and complementarity residuals scaled by the size
// of the multipliers, primal residual unscaled.
void SqpSolver::kkt_error(Errors& e) {
  model_.kkt().jacobian_transpose_times(lambda_, dual_residual_);
  dual_residual_ += grad_ + z_;
  e.dual = dual_residual_.lpNorm<Eigen::Infinity>();
  e.primal = max_violation(g_);
  e.complementarity = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double slack = z_[i] > 0.0 ? x_hi_[i] - x_[i] : x_[i] - x_lo_[i];
    e.complementarity = std::max(e.complementarity, std::abs(z_[i]) * (is_finite_bound(slack) ? std::abs(slack) : 1.0));
  }
  for (int i = 0; i < m_; ++i) {
    if (g_lo_[i] == g_hi_[i]) continue;
    const double slack = lambda_[i] > 0.0 ? g_hi_[i] - g_[i] : g_[i] - g_lo_[i];
    e.complementarity = std::max(e.complementarity, std::abs(lambda_[i]) * (is_finite_bound(slack) ? std::abs(slack) : 1.0));
  }
  const double s_max = 100.0;
  const double s_d = std::max(s_max, (lambda_.lpNorm<1>() + z_.lpNorm<1>()) / std::max(1, n_ + m_)) / s_max;
  const double s_c = std::max(s_max, z_.lpNorm<1>() / std::max(1, n_)) / s_max;
  e.overall = std::max({e.dual / s_d, e.primal, e.complementarity / s_c});
}

bool SqpSolver::acceptable_to_filter(double theta, double phi) const {
  for (const FilterEntry& e : filter_)
    if (theta >= e.theta && phi >= e.phi) return false;
  return true;
}

void SqpSolver::add_to_filter(double theta, double phi) {
  const FilterEntry entry{(1.0 - kGammaTheta) * theta, phi - kGammaPhi * theta};
  // Entries the new one dominates are redundant; dropping them bounds the filter.
  std::erase_if(filter_, [&](const FilterEntry& e) { return e.theta >= entry.theta && e.phi >= entry.phi; });
  if (filter_.size() == kFilterCapacity) filter_.pop_back();
  filter_.push_back(entry);
}

bool SqpSolver::acceptable_trial(double theta_trial, double f_trial, double alpha, const Reference& ref, bool& f_type) const {
  if (theta_trial > theta_max_ || !acceptable_to_filter(theta_trial, f_trial)) return false;
  const bool switching =
      ref.slope < 0.0 && alpha * std::pow(-ref.slope, kSwitchSPhi) > kSwitchDelta * std::pow(ref.theta, kSwitchSTheta);
  f_type = ref.theta <= theta_min_ && switching;
  if (f_type) return f_trial <= ref.phi + kArmijoEta * alpha * ref.slope;
  return theta_trial <= (1.0 - kGammaTheta) * ref.theta || f_trial <= ref.phi - kGammaPhi * ref.theta;
}

bool SqpSolver::second_order_correction(const Reference& ref, double& f_trial, bool& f_type) {
  // Re-linearise the constraints at the rejected full step x + d: the QP's rows become
  // g(x + d) + J (d_soc - d), the same matrix and gradient.
  model_.kkt().jacobian_times(d_, jd_);
  g_soc_ = g_trial_ - jd_;
  warm_qp_ = false;  // the last QP's slacks belong to x + d, not to x
  if (solve_qp(g_soc_) != QpStatus::solved) return false;
  x_trial_ = x_ + qp_.primal();
  project_to_bounds(x_trial_);
  double f_soc = 0.0;
  if (!model_.evaluate_values(x_trial_, f_soc, g_soc_) || !acceptable_trial(violation(g_soc_), f_soc, 1.0, ref, f_type))
    return false;
  d_ = qp_.primal();
  qp_lambda_ = qp_.row_multipliers();
  qp_z_ = qp_.variable_multipliers();
  g_trial_ = g_soc_;
  f_trial = f_soc;
  return true;
}

bool SqpSolver::backtrack(const Reference& here, double& f_trial, double& alpha, bool& f_type) {
  // Waechter & Biegler's minimal step: below it no trial can pass the filter's tests.
  double alpha_min = kGammaTheta;
  if (here.slope < 0.0) {
    alpha_min = std::min(alpha_min, kGammaPhi * here.theta / -here.slope);
    if (here.theta <= theta_min_)
      alpha_min =
          std::min(alpha_min, kSwitchDelta * std::pow(here.theta, kSwitchSTheta) / std::pow(-here.slope, kSwitchSPhi));
  }
  alpha_min = std::max(kGammaAlpha * alpha_min, 1e-12);
  for (alpha = 0.5; alpha >= alpha_min; alpha *= 0.5) {
    x_trial_ = x_ + alpha * d_;
    project_to_bounds(x_trial_);
    if (!model_.evaluate_values(x_trial_, f_trial, g_trial_)) continue;  // outside the domain: shorten
    if (acceptable_trial(violation(g_trial_), f_trial, alpha, here, f_type)) return true;
  }
  return false;
}

std::array<std::pair<Eigen::VectorXd*, Eigen::VectorXd*>, 7> SqpSolver::watchdog_copies() {
  return {{{&watchdog_x_, &x_},
           {&watchdog_g_, &g_},
           {&watchdog_lambda_, &lambda_},
           {&watchdog_z_, &z_},
           {&watchdog_d_, &d_},
           {&watchdog_qp_lambda_, &qp_lambda_},
           {&watchdog_qp_z_, &qp_z_}}};
}

SqpSolver::Reference SqpSolver::return_to_watchdog_start() {
  f_ = watchdog_f_;
  delta_last_ = watchdog_delta_last_;
  for (auto [stored, live] : watchdog_copies()) *live = *stored;
  // The gradient and the model's Jacobian and Hessian back at the stored iterate (the
  // tentative points overwrote them): the backtrack, a restoration phase and the final
  // KKT error are judged there. The same evaluation was finite at this point before.
  model_.evaluate_derivatives(x_, lambda_, grad_);
  watchdog_trial_ = 0;
  ++watchdog_returns_;
  return watchdog_ref_;
}

bool SqpSolver::regularise() {
  // Curvature is tested as Ipopt tests its barrier KKT matrix: the fixed and strongly
  // active bounds and inequality rows hold their directions, nearly active ones carry
  // their barrier weight |multiplier| / slack. The second-order conditions do not ask
  // for positive curvature along directions that leave active constraints, and
  // without the weights of the nearly active rows (slacks 1e-6..1e-4 at the late
  // take-off iterates, weights ~10..1e3) the test demands curvature the QP's own
  // barrier terms provide (delta then never returns to 0).
  for (int i = 0; i < n_; ++i)
    curvature_w_variables_[i] = fixed_[i] ? kFixedWeight : curvature_weight(x_[i], x_lo_[i], x_hi_[i], z_[i], kNearlyActiveBound);
  for (int i = 0; i < m_; ++i)
    curvature_w_rows_[i] = g_lo_[i] == g_hi_[i] ? 0.0 : curvature_weight(g_[i], g_lo_[i], g_hi_[i], lambda_[i], kInfinity);
  QpKktSystem& kkt = model_.kkt();
  kkt.set_regularisation(0.0);
  if (kkt.is_convex(curvature_w_variables_, curvature_w_rows_)) return true;
  double delta = delta_last_ == 0.0 ? kDeltaFirst : std::max(kDeltaMin, kDeltaDecrease * delta_last_);
  const double increase = delta_last_ == 0.0 ? kDeltaIncreaseFirst : kDeltaIncrease;
  for (; delta <= kDeltaMax; delta *= increase) {
    kkt.set_regularisation(delta);
    if (kkt.is_convex(curvature_w_variables_, curvature_w_rows_)) {
      delta_last_ = delta;
      return true;
    }
  }
  return false;
}

QpStatus SqpSolver::solve_qp(ConstVec g_linearised) {
  for (int i = 0; i < n_; ++i) {
    qp_d_lo_[i] = is_finite_bound(x_lo_[i]) ? x_lo_[i] - x_[i] : -kInfinity;
    qp_d_hi_[i] = is_finite_bound(x_hi_[i]) ? x_hi_[i] - x_[i] : kInfinity;
  }
  for (int i = 0; i < m_; ++i) {
    qp_r_lo_[i] = is_finite_bound(g_lo_[i]) ? g_lo_[i] - g_linearised[i] : -kInfinity;
    qp_r_hi_[i] = is_finite_bound(g_hi_[i]) ? g_hi_[i] - g_linearised[i] : kInfinity;
  }
  // Inexact SQP: far from the solution the QP need not be solved to full accuracy
  // (saves interior-point iterations); near it, the QP tolerance is the configured one.
  QpOptions qp_options = options_.qp;
  qp_options.tolerance = std::max(options_.qp.tolerance, std::min(1e-6, 1e-4 * current_error_));
  // After a full step the last QP's slacks and multipliers start the next one (pushed
  // off the boundary by the current KKT error, at most kQpWarmStartPush); a failed warm
  // start is retried cold.
  if (warm_qp_) qp_options.warm_start_push = std::max(kQpWarmStartPushMin, std::min(kQpWarmStartPush, current_error_));
  QpStatus status = qp_.solve(model_.kkt(), grad_, qp_d_lo_, qp_d_hi_, qp_r_lo_, qp_r_hi_, qp_options);
  if (qp_options.warm_start_push > 0.0 && status != QpStatus::solved) {
    qp_iterations_total_ += qp_.iterations();
    iteration_qp_ += qp_.iterations();
    qp_options.warm_start_push = 0.0;
    warm_qp_ = false;
    status = qp_.solve(model_.kkt(), grad_, qp_d_lo_, qp_d_hi_, qp_r_lo_, qp_r_hi_, qp_options);
  }
  qp_iterations_total_ += qp_.iterations();
  iteration_qp_ += qp_.iterations();
  return status;
}

const SqpResult& SqpSolver::finish(SqpStatus status, const char* message, int iteration) {
  result_.status = status;
  result_.message.assign(message);
  result_.iterations = iteration;
  result_.qp_iterations = qp_iterations_total_;
  result_.watchdog_starts = watchdog_starts_;
  result_.watchdog_returns = watchdog_returns_;
  result_.objective = f_;
  if (n_ > 0) {
    Errors e;
    kkt_error(e);
    result_.kkt_error = e.overall;
    result_.constraint_violation = e.primal;
  }
  result_.x = x_;
  result_.lambda = lambda_;
  result_.z = z_;
  if (options_.log) {
    // Streamed, not formatted into a fixed buffer: the message has no length limit.
    char objective[32];
    std::snprintf(objective, sizeof objective, "%.10e", f_);
    *options_.log << "SQP: " << to_string(status) << " after " << iteration << " iterations (" << qp_iterations_total_
                  << " QP iterations): " << message << ", objective " << objective << "\n";
  }
  return result_;
}

bool SqpSolver::restore(double theta, double phi, SqpStatus& status, const char*& message) {
  status = SqpStatus::infeasible;
  if (!options_.restoration) {
    message = "no acceptable step and restoration disabled";
    return false;
  }
  if (theta <= 0.0) {
    status = SqpStatus::numerical_failure;
    message = "line search failed at a feasible point";
    return false;
  }
  if (!restoration_solver_) {  // created once, on first need
    auto nlp = std::make_unique<RestorationNlp>(model_.as_nlp());
    restoration_model_ = std::make_unique<GeneralModel>(*nlp);
    restoration_nlp_ = std::move(nlp);
    SqpOptions inner = options_;
    inner.restoration = false;
    inner.log = nullptr;
    restoration_solver_ = std::make_unique<SqpSolver>(*restoration_model_, inner);
    restoration_start_.setZero(n_ + 2 * m_);
    restoration_solver_->stop_early = [this](ConstVec xr) {
      x_trial_ = xr.head(n_);
      double f_trial = 0.0;
      if (!model_.evaluate_values(x_trial_, f_trial, g_trial_)) return false;
      const double theta_trial = violation(g_trial_);
      return theta_trial <= options_.constraint_violation_tolerance * 1e-2 ||
             (theta_trial <= kRestorationReduction * restoration_theta_ && acceptable_to_filter(theta_trial, f_trial));
    };
  }
  add_to_filter(theta, phi);
  restoration_theta_ = theta;
  auto& restoration_nlp = static_cast<RestorationNlp&>(*restoration_nlp_);
  restoration_nlp.reset(x_, g_, g_lo_, g_hi_);
  restoration_start_ = restoration_nlp.start();
  const SqpResult& r = restoration_solver_->solve(WarmStart{&restoration_start_, nullptr, nullptr});
  qp_iterations_total_ += r.qp_iterations;
  // A restoration problem its own set-up refused (its bounds are this problem's) has an
  // empty result: report the refusal, never read the point it does not have.
  if (r.status == SqpStatus::invalid_problem || r.x.size() != restoration_start_.size()) {
    status = SqpStatus::invalid_problem;
    message = r.message.c_str();
    return false;
  }
  x_ = r.x.head(n_);
  if (!model_.evaluate_values(x_, f_, g_)) {
    status = SqpStatus::numerical_failure;
    message = "restoration ended at a point where the functions are not finite";
    return false;
  }
  const double theta_new = violation(g_);
  if (!restoration_solver_->stopped_early_ && theta_new > options_.constraint_violation_tolerance) {
    message = r.status == SqpStatus::converged || r.status == SqpStatus::acceptable
                  ? "locally infeasible: restoration converged to a minimiser of the constraint violation"
                  : "restoration phase made no progress";
    return false;
  }
  lambda_.setZero();
  z_.setZero();
  if (!model_.evaluate_derivatives(x_, lambda_, grad_)) {
    status = SqpStatus::numerical_failure;
    message = "derivatives not finite after restoration";
    return false;
  }
  return true;
}

void SqpSolver::log_iteration(int iteration, const Errors& e, double step_norm, double alpha, char kind) {
  if (!options_.log) return;
  char line[200];
  if (iteration % 10 == 0) {
    std::snprintf(line, sizeof line, "%5s %16s %9s %9s %9s %9s %9s %5s\n", "iter", "objective", "inf_pr", "inf_du", "|d|", "alpha",
                  "delta", "qp_it");
    *options_.log << line;
  }
  std::snprintf(line, sizeof line, "%5d %16.9e %9.2e %9.2e %9.2e %9.2e%c %9.2e %5d\n", iteration, f_, e.primal, e.dual, step_norm,
                alpha, kind, model_.kkt().regularisation(), iteration_qp_);
  *options_.log << line;
}

const SqpResult& SqpSolver::solve(const WarmStart& warm) {
  qp_iterations_total_ = 0;
  stopped_early_ = false;
  f_ = 0.0;
  if (!setup_error_.empty()) return finish(SqpStatus::invalid_problem, setup_error_.c_str(), 0);
  if ((warm.x && warm.x->size() != n_) || (warm.lambda && warm.lambda->size() != m_) || (warm.z && warm.z->size() != n_))
    return finish(SqpStatus::invalid_problem, "warm start vectors do not match the problem's dimensions", 0);
  if (warm.x)
    x_ = *warm.x;
  else
    model_.initial_point(x_);
  project_to_bounds(x_);
  if (warm.lambda)
    lambda_ = *warm.lambda;
  else
    lambda_.setZero();
  if (warm.z)
    z_ = *warm.z;
  else
    z_.setZero();
  if (!x_.allFinite() || !model_.evaluate_values(x_, f_, g_))
    return finish(SqpStatus::numerical_failure, "objective or constraints not finite at the starting point", 0);
  if (!model_.evaluate_derivatives(x_, lambda_, grad_))
    return finish(SqpStatus::numerical_failure, "derivatives not finite at the starting point", 0);
  const double theta0 = violation(g_);
  theta_max_ = 1e4 * std::max(1.0, theta0);
  theta_min_ = 1e-4 * std::max(1.0, theta0);
  filter_.clear();
  delta_last_ = 0.0;
  warm_qp_ = false;
  watchdog_trial_ = cut_steps_in_a_row_ = 0;
  watchdog_starts_ = watchdog_returns_ = 0;
  int acceptable_count = 0;
  double step_norm = 0.0, alpha = 0.0;
  char kind = ' ';
  for (int iteration = 0;; ++iteration) {
    Errors e;
    kkt_error(e);
    current_error_ = e.overall;
    log_iteration(iteration, e, step_norm, alpha, kind);
    iteration_qp_ = 0;
    if (e.overall <= options_.tolerance && e.primal <= options_.constraint_violation_tolerance && e.dual <= 1.0)
      return finish(SqpStatus::converged, "scaled KKT error below tolerance", iteration);
    acceptable_count = e.overall <= options_.acceptable_tolerance ? acceptable_count + 1 : 0;
    if (acceptable_count >= options_.acceptable_iterations)
      return finish(SqpStatus::acceptable, "KKT error below the acceptable tolerance for several iterations", iteration);
    if (iteration >= options_.max_iterations) return finish(SqpStatus::iteration_limit, "iteration limit reached", iteration);
    // In a watchdog, no convex QP or a failed one at the tentative point sends the solver
    // back to the watchdog's start (below) instead of stopping there.
    const bool convex = regularise();
    if (!convex && watchdog_trial_ == 0)
      return finish(SqpStatus::numerical_failure, "no regularisation makes the QP convex", iteration);

    double theta = violation(g_), phi = f_;
    QpStatus qp_status = convex ? solve_qp(g_) : QpStatus::numerical_failure;
    // A singular Newton matrix or a stalled QP: regularise harder and retry.
    for (int retry = 0;
         convex && (qp_status == QpStatus::numerical_failure || qp_status == QpStatus::iteration_limit) && retry < 6; ++retry) {
      model_.kkt().set_regularisation(std::max(10.0 * model_.kkt().regularisation(), kDeltaFirst));
      qp_status = solve_qp(g_);
    }
    if (qp_status == QpStatus::numerical_failure && watchdog_trial_ == 0)
      return finish(SqpStatus::numerical_failure, "QP solver failed", iteration);
    bool accepted = false, f_type = false, tentative = false;
    double f_trial = 0.0;
    Reference ref{theta, phi, 0.0};
    if (qp_status == QpStatus::solved) {
      d_ = qp_.primal();
      qp_lambda_ = qp_.row_multipliers();
      qp_z_ = qp_.variable_multipliers();
      // Acceptance is judged against the current iterate, or in a watchdog against
      // the iterate it started from (its theta, f and step slope).
      ref = watchdog_trial_ > 0 ? watchdog_ref_ : Reference{theta, phi, grad_.dot(d_)};
      bool full_step_bounded = false;
      kind = ' ';
      alpha = 1.0;
      x_trial_ = x_ + d_;
      project_to_bounds(x_trial_);
      if (model_.evaluate_values(x_trial_, f_trial, g_trial_)) {  // else outside the domain: shorten
        const double theta_trial = violation(g_trial_);
        full_step_bounded = theta_trial <= theta_max_;
        accepted = acceptable_trial(theta_trial, f_trial, 1.0, ref, f_type);
        if (!accepted && theta_trial >= theta && second_order_correction(ref, f_trial, f_type)) {
          accepted = true;
          kind = 's';
        }
      }
      if (accepted) {
        watchdog_trial_ = 0;  // a watchdog, if any, has paid off
      } else if (full_step_bounded && (watchdog_trial_ > 0 ? watchdog_trial_ < options_.watchdog_iterations
                                                           : options_.watchdog_iterations > 0 &&
                                                                 cut_steps_in_a_row_ >= options_.watchdog_trigger &&
                                                                 model_.kkt().regularisation() == 0.0)) {
        // Watchdog (Chamberlain et al. 1982): take the rejected full step tentatively;
        // one of the next full steps must be acceptable against the stored iterate.
        // Only from an unregularised QP: its step is the Newton step of a model convex
        // on the constraints' null space, whose full steps converge locally however the
        // filter judges the first one (a Maratos-type rejection); a step of a QP
        // regularised by delta is not, and tentative steps there wander (pendulum
        // N = 200: to another local optimum).
        if (watchdog_trial_ == 0) {
          watchdog_ref_ = ref;
          watchdog_f_ = f_;
          watchdog_delta_last_ = delta_last_;
          for (auto [stored, live] : watchdog_copies()) *stored = *live;  // preallocated: no allocation
          ++watchdog_starts_;
        }
        ++watchdog_trial_;
        // The next QP starts warm (a full step) from the last QP's slacks, which after a
        // rejected second-order correction are the correction's, not the distances at
        // x + d: measured on the pendulum, a cold start there takes 77 / 86 IP
        // iterations (N = 100 / 200) against 76 / 84.
        x_trial_ = x_ + d_;  // the second-order correction may have overwritten it
        project_to_bounds(x_trial_);
        accepted = tentative = true;
        kind = 'w';
      } else if (watchdog_trial_ == 0) {
        accepted = backtrack(ref, f_trial, alpha, f_type);
      }
    }
    // The watchdog's full steps did not pay off, or there is no step (or no derivatives)
    // at its last point: back to the stored iterate and its step, whose full length was
    // rejected there, backtracked from 1/2 as without the watchdog (its second-order
    // correction was tried there already).
    auto return_and_backtrack = [&] {
      ref = return_to_watchdog_start();
      theta = ref.theta;
      phi = ref.phi;
      kind = 'x';
      tentative = false;
      return backtrack(ref, f_trial, alpha, f_type);
    };
    auto take_step = [&] {
      if (!f_type && !tentative) add_to_filter(ref.theta, ref.phi);
      cut_steps_in_a_row_ = alpha < 1.0 ? cut_steps_in_a_row_ + 1 : 0;
      step_norm = alpha * d_.lpNorm<Eigen::Infinity>();
      lambda_ += alpha * (qp_lambda_ - lambda_);
      z_ += alpha * (qp_z_ - z_);
      x_ = x_trial_;
      f_ = f_trial;
      g_ = g_trial_;
      warm_qp_ = alpha == 1.0;
      return model_.evaluate_derivatives(x_, lambda_, grad_);
    };
    if (!accepted && watchdog_trial_ > 0) accepted = return_and_backtrack();
    bool derivatives_finite = false;
    if (accepted) {
      derivatives_finite = take_step();
      if (!derivatives_finite && tentative && (accepted = return_and_backtrack())) derivatives_finite = take_step();
    }
    if (!accepted) {
      SqpStatus status;
      const char* message;
      if (!restore(theta, phi, status, message)) return finish(status, message, iteration);
      kind = 'r';
      warm_qp_ = false;
      alpha = 1.0;
      step_norm = 0.0;
      continue;
    }
    if (!derivatives_finite)
      return finish(SqpStatus::numerical_failure, "derivatives not finite at an accepted iterate", iteration);
    if (stop_early && stop_early(x_)) {
      stopped_early_ = true;
      return finish(SqpStatus::converged, "stopped by the caller's criterion", iteration + 1);
    }
  }
}

SqpResult solve_sqp(Nlp& nlp, const SqpOptions& options) {
  GeneralModel model(nlp);
  SqpSolver solver(model, options);
  return solver.solve();
}

SqpResult solve_sqp(OcpProblem& ocp, const SqpOptions& options) {
  OcpModel model(ocp);
  SqpSolver solver(model, options);
  return solver.solve();
}

}  // namespace springbok::solver
