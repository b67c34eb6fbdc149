#include "springbok/solver/interior_point.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>

#include "ip_sides.hpp"

namespace springbok::solver {

namespace {
// Waechter & Biegler's (Ipopt's) line-search constants.
constexpr double kSwitchDelta = 1.0, kSwitchSTheta = 1.1, kSwitchSPhi = 2.3, kArmijoEta = 1e-8, kAlphaMinFraction = 0.05;
constexpr double kSocReduction = 0.99;
constexpr int kMaxSoc = 4;
// Inertia correction (Ipopt's delta_w rule): first 1e-4, then x100 until the reduced
// Hessian is positive definite; later first delta_last / 3, then x8.
constexpr double kDeltaFirst = 1e-4, kDeltaMin = 1e-20, kDeltaMax = 1e40, kDeltaIncreaseFirst = 100.0, kDeltaIncrease = 8.0,
                 kDeltaDecrease = 1.0 / 3.0;
constexpr double kScalingMax = 100.0;  // Ipopt's s_max
}  // namespace

bool Filter::acceptable(double theta, double phi) const {
  for (const Entry& e : entries_)
    if (theta >= e.theta && phi >= e.phi) return false;
  return true;
}

void Filter::add(double theta, double phi) {
  const Entry entry{(1.0 - kGammaTheta) * theta, phi - kGammaPhi * theta};
  std::erase_if(entries_, [&](const Entry& e) { return e.theta >= entry.theta && e.phi >= entry.phi; });
  entries_.push_back(entry);
}

double BarrierRule::next(double mu, double tolerance) const {
  return std::max(tolerance / 10.0, std::min(kappa_mu * mu, std::pow(mu, theta_mu)));
}

InteriorPointSolver::InteriorPointSolver(SqpModel& model, IpOptions options)
    : model_(model), options_(options), xs_(std::make_unique<ip::Sides>()), ss_(std::make_unique<ip::Sides>()) {
  setup_error_ = model.validation_error();
  n_ = setup_error_.empty() ? model.num_variables() : 0;
  m_ = setup_error_.empty() ? model.num_constraints() : 0;
  for (Eigen::VectorXd* v : {&x_lo_, &x_hi_, &x_, &zf_, &grad_, &jty_, &dx_, &dzf_, &x_trial_, &sigma_x_, &rx_, &rhs_d_, &rhs_f_,
                             &dx_keep_, &dzf_keep_, &result_.x, &result_.z})
    v->setZero(n_);
  for (Eigen::VectorXd* v : {&g_lo_, &g_hi_, &s_, &y_, &g_, &ds_, &dy_, &s_trial_, &g_trial_, &c_, &c_soc_, &sigma_s_, &rs_, &q_,
                             &rhs_e_, &jdx_, &ds_keep_, &dy_keep_, &result_.lambda})
    v->setZero(m_);
  if (!setup_error_.empty()) return;
  model.bounds(x_lo_, x_hi_, g_lo_, g_hi_);
  // Crossed bounds (lower > upper) are refused by validate_nlp / validate_ocp above.
  const QpKktSystem& kkt = model.kkt();
  equality_.assign(m_, 0);
  fixed_.assign(n_, 0);
  for (int i = 0; i < m_; ++i) equality_[i] = kkt.row_is_equality(i) ? 1 : 0;
  for (int i = 0; i < n_; ++i) fixed_[i] = kkt.variable_is_fixed(i) ? 1 : 0;
  xs_->setup(x_lo_, x_hi_, fixed_);
  ss_->setup(g_lo_, g_hi_, equality_);
}

InteriorPointSolver::~InteriorPointSolver() = default;

double InteriorPointSolver::violation(ConstVec g, ConstVec s) const {
  double theta = 0.0;
  for (int i = 0; i < m_; ++i) theta += std::abs(equality_[i] ? g[i] - g_lo_[i] : g[i] - s[i]);
  return theta;
}

double InteriorPointSolver::barrier_merit(double f, ConstVec x, ConstVec s) const {
  return f + xs_->barrier(x, mu_) + ss_->barrier(s, mu_);
}

// Ipopt's scaled optimality error of the barrier problem at mu (mu = 0: of the NLP).
void InteriorPointSolver::errors(double mu, double& overall, double& primal, double& dual, double& complementarity) {
  rx_ = grad_ + jty_;
  for (int i = 0; i < n_; ++i)
    if (fixed_[i]) rx_[i] += zf_[i];
  xs_->add_multipliers(rx_);
  dual = rx_.lpNorm<Eigen::Infinity>();
  for (int i = 0; i < m_; ++i) {
    if (equality_[i]) continue;
    double r = -y_[i];
    if (ss_->has_lo[i]) r -= ss_->zl[i];
    if (ss_->has_hi[i]) r += ss_->zu[i];
    dual = std::max(dual, std::abs(r));
  }
  for (int i = 0; i < m_; ++i) c_[i] = equality_[i] ? g_[i] - g_lo_[i] : g_[i] - s_[i];
  primal = m_ > 0 ? c_.lpNorm<Eigen::Infinity>() : 0.0;
  complementarity = std::max(xs_->complementarity(x_, mu), ss_->complementarity(s_, mu));
  const int sides = xs_->count() + ss_->count();
  const double bound_multipliers = xs_->multiplier_sum() + ss_->multiplier_sum() + zf_.lpNorm<1>();
  const double s_d = std::max(kScalingMax, (y_.lpNorm<1>() + bound_multipliers) / std::max(1, n_ + m_)) / kScalingMax;
  const double s_c = std::max(kScalingMax, (xs_->multiplier_sum() + ss_->multiplier_sum()) / std::max(1, sides)) / kScalingMax;
  overall = std::max({dual / s_d, primal, complementarity / s_c});
}

bool InteriorPointSolver::evaluate_derivatives() {
  if (!model_.evaluate_derivatives(x_, y_, grad_)) return false;
  model_.kkt().jacobian_transpose_times(y_, jty_);
  return jty_.allFinite();
}

// Inertia correction: the backend's factorisation fails unless the reduced Hessian is
// positive definite (the Riccati recursion's Cholesky factors of the reduced control
// Hessians and of P_0; the sparse LDL's negative pivots); then delta I is added.
bool InteriorPointSolver::factorise() {
  QpKktSystem& kkt = model_.kkt();
  xs_->barrier_terms(x_);
  ss_->barrier_terms(s_);
  sigma_x_ = xs_->sigma;
  sigma_s_ = ss_->sigma;
  regularised_ = false;
  kkt.set_regularisation(0.0);
  ++factorizations_;
  if (kkt.factor_convex(sigma_x_, sigma_s_)) return true;
  regularised_ = true;
  double delta = delta_last_ == 0.0 ? kDeltaFirst : std::max(kDeltaMin, kDeltaDecrease * delta_last_);
  const double increase = delta_last_ == 0.0 ? kDeltaIncreaseFirst : kDeltaIncrease;
  for (; delta <= kDeltaMax; delta *= increase) {
    kkt.set_regularisation(delta);
    ++factorizations_;
    if (kkt.factor_convex(sigma_x_, sigma_s_)) {
      delta_last_ = delta;
      return true;
    }
  }
  return false;
}

// The primal-dual Newton step of the barrier problem with the slacks and the bound
// multipliers eliminated:
//   (W + delta I + Sigma_x + J_I' Sigma_s J_I) dx + J_E' dy_E = -r_x - J_I'(Sigma_s c_I + r_s),
//   J_E dx = -c_E,  ds = J_I dx + c_I,  dy_I = Sigma_s ds + r_s,
// r_x, r_s the barrier problem's dual residuals. With `second_order` the constraint
// residuals are c_soc_ (Waechter & Biegler's correction), the matrix the last one.
void InteriorPointSolver::direction(bool second_order) {
  const Eigen::VectorXd& c = second_order ? c_soc_ : c_;
  QpKktSystem& kkt = model_.kkt();
  rx_ = grad_ + jty_;
  for (int i = 0; i < n_; ++i)
    if (fixed_[i]) rx_[i] += zf_[i];
  xs_->add_barrier_gradient(x_, mu_, rx_);
  rs_ = -y_;
  ss_->add_barrier_gradient(s_, mu_, rs_);
  for (int i = 0; i < m_; ++i) {
    q_[i] = equality_[i] ? 0.0 : sigma_s_[i] * c[i] + rs_[i];
    rhs_e_[i] = equality_[i] ? -c[i] : 0.0;
  }
  kkt.jacobian_transpose_times(q_, rhs_d_);
  rhs_d_ = -(rx_ + rhs_d_);
  rhs_f_.setZero();  // fixed variables sit on their value
  kkt.solve(rhs_d_, rhs_e_, rhs_f_, dx_, dy_, dzf_);
  kkt.jacobian_times(dx_, jdx_);
  for (int i = 0; i < m_; ++i) {
    if (equality_[i]) {
      ds_[i] = 0.0;
      continue;
    }
    ds_[i] = jdx_[i] + c[i];
    dy_[i] = sigma_s_[i] * ds_[i] + rs_[i];
  }
  xs_->multiplier_steps(x_, dx_, mu_);
  ss_->multiplier_steps(s_, ds_, mu_);
}

double InteriorPointSolver::fraction_to_boundary(double tau) const {
  return ss_->primal_step(s_, ds_, tau, xs_->primal_step(x_, dx_, tau, 1.0));
}

double InteriorPointSolver::multiplier_step(double tau) const { return ss_->dual_step(tau, xs_->dual_step(tau, 1.0)); }

bool InteriorPointSolver::evaluate_trial(double alpha, Trial& t) {
  x_trial_ = x_ + alpha * dx_;
  s_trial_ = s_ + alpha * ds_;
  if (!model_.evaluate_values(x_trial_, t.f, g_trial_)) return false;
  f_trial_ = t.f;
  t.theta = violation(g_trial_, s_trial_);
  t.phi = barrier_merit(t.f, x_trial_, s_trial_);
  return std::isfinite(t.phi);
}

bool InteriorPointSolver::acceptable(const Trial& t, double alpha, bool& f_type) const {
  f_type = false;
  if (t.theta > theta_max_ || !filter_.acceptable(t.theta, t.phi)) return false;
  const bool switching =
      slope_ < 0.0 && alpha * std::pow(-slope_, kSwitchSPhi) > kSwitchDelta * std::pow(theta_, kSwitchSTheta);
  if (theta_ <= theta_min_ && switching) {
    f_type = true;
    return t.phi <= phi_ + kArmijoEta * alpha * slope_;
  }
  return t.theta <= (1.0 - Filter::kGammaTheta) * theta_ || t.phi <= phi_ - Filter::kGammaPhi * theta_;
}

// Backtracking from the largest step the fraction-to-boundary rule allows; after a
// rejected first trial that did not reduce the violation, up to kMaxSoc second-order
// corrections. On success x_trial_, s_trial_, g_trial_ and the step hold the new point.
bool InteriorPointSolver::line_search(double& alpha, bool& f_type, char& kind) {
  const double tau = std::max(ip::kTauMin, 1.0 - mu_);
  const double alpha_max = fraction_to_boundary(tau);
  double alpha_min = Filter::kGammaTheta;
  if (slope_ < 0.0) {
    alpha_min = std::min(alpha_min, Filter::kGammaPhi * theta_ / -slope_);
    if (theta_ <= theta_min_)
      alpha_min = std::min(alpha_min, kSwitchDelta * std::pow(theta_, kSwitchSTheta) / std::pow(-slope_, kSwitchSPhi));
  }
  alpha_min = std::max(kAlphaMinFraction * alpha_min, std::numeric_limits<double>::epsilon());
  kind = ' ';
  Trial t;
  for (alpha = alpha_max; alpha >= alpha_min * alpha_max; alpha *= 0.5) {
    if (!evaluate_trial(alpha, t)) continue;  // outside the functions' domain: shorten
    if (acceptable(t, alpha, f_type)) break;
    if (alpha != alpha_max || !options_.second_order_correction || t.theta < theta_) continue;
    // Second-order correction: the constraint residuals of the rejected trial point
    // added to the step's, the same matrix.
    dx_keep_ = dx_;
    ds_keep_ = ds_;
    dy_keep_ = dy_;
    dzf_keep_ = dzf_;
    for (int i = 0; i < m_; ++i) c_soc_[i] = alpha * c_[i] + (equality_[i] ? g_trial_[i] - g_lo_[i] : g_trial_[i] - s_trial_[i]);
    double theta_old = t.theta;
    bool corrected = false;
    for (int p = 0; p < kMaxSoc && !corrected; ++p) {
      direction(true);
      const double alpha_soc = fraction_to_boundary(tau);
      Trial ts;
      if (!evaluate_trial(alpha_soc, ts)) break;
      if (acceptable(ts, alpha_soc, f_type)) {
        corrected = true;
        alpha = alpha_soc;
        t = ts;
        break;
      }
      if (ts.theta > kSocReduction * theta_old) break;
      theta_old = ts.theta;
      for (int i = 0; i < m_; ++i)
        c_soc_[i] = alpha_soc * c_soc_[i] + (equality_[i] ? g_trial_[i] - g_lo_[i] : g_trial_[i] - s_trial_[i]);
    }
    if (corrected) {
      kind = 's';
      ++result_.second_order_corrections;
      return true;
    }
    dx_ = dx_keep_;  // back to the uncorrected step
    ds_ = ds_keep_;
    dy_ = dy_keep_;
    dzf_ = dzf_keep_;
    xs_->multiplier_steps(x_, dx_, mu_);
    ss_->multiplier_steps(s_, ds_, mu_);
  }
  if (alpha < alpha_min * alpha_max) return false;
  // evaluate_trial may have been called for a later, shorter alpha only on failure; the
  // accepted point is the one just evaluated.
  return true;
}

void InteriorPointSolver::accept(double alpha, double alpha_z) {
  x_ = x_trial_;
  s_ = s_trial_;
  f_ = f_trial_;
  g_ = g_trial_;
  y_ += alpha * dy_;
  zf_ += alpha * dzf_;
  xs_->step_multipliers(x_, alpha_z, mu_);
  ss_->step_multipliers(s_, alpha_z, mu_);
}

void InteriorPointSolver::initialise(const WarmStart& warm) {
  const bool warm_duals = warm.lambda && warm.z;
  mu_ = warm_duals ? options_.warm_mu_init : options_.mu_init;
  if (warm.x)
    x_ = *warm.x;
  else
    model_.initial_point(x_);
  for (int i = 0; i < n_; ++i)
    if (fixed_[i]) x_[i] = x_lo_[i];
  xs_->push_inside(x_, warm_duals ? options_.warm_bound_push : ip::kColdBoundPush);
  y_.setZero();
  zf_.setZero();
  if (warm_duals) y_ = *warm.lambda;
  auto start_multipliers = [&](ip::Sides& sides, ConstVec v, const Eigen::VectorXd* z) {
    for (int i : sides.active) {
      if (!z) {
        sides.zl[i] = sides.has_lo[i] ? 1.0 : 0.0;
        sides.zu[i] = sides.has_hi[i] ? 1.0 : 0.0;
        continue;
      }
      // The neighbour's multiplier where it has one, the barrier's mu / slack elsewhere.
      if (sides.has_lo[i]) sides.zl[i] = std::max(-(*z)[i], mu_ / (v[i] - sides.lo[i]));
      if (sides.has_hi[i]) sides.zu[i] = std::max((*z)[i], mu_ / (sides.hi[i] - v[i]));
    }
  };
  start_multipliers(*xs_, x_, warm_duals ? warm.z : nullptr);
  if (warm_duals)
    for (int i = 0; i < n_; ++i)
      if (fixed_[i]) zf_[i] = (*warm.z)[i];
}

void InteriorPointSolver::log_iteration(int iteration, double primal, double dual, double alpha, char kind) {
  if (!options_.log) return;
  char line[200];
  if (iteration % 10 == 0) {
    std::snprintf(line, sizeof line, "%5s %16s %9s %9s %6s %9s %9s %9s\n", "iter", "objective", "inf_pr", "inf_du", "lg(mu)",
                  "|dx|", "delta", "alpha");
    *options_.log << line;
  }
  std::snprintf(line, sizeof line, "%5d %16.9e %9.2e %9.2e %6.2f %9.2e %9.2e %9.2e%c\n", iteration, f_, primal, dual,
                std::log10(mu_), dx_.lpNorm<Eigen::Infinity>(), regularised_ ? delta_last_ : 0.0, alpha, kind);
  *options_.log << line;
}

const IpResult& InteriorPointSolver::finish(SqpStatus status, const char* message, int iteration) {
  result_.status = status;
  result_.message = message;
  result_.iterations = iteration;
  result_.factorizations = factorizations_;
  result_.objective = f_;
  result_.mu = mu_;
  if (n_ > 0 && status != SqpStatus::invalid_problem) {
    double primal = 0.0, dual = 0.0, complementarity = 0.0;
    errors(0.0, result_.kkt_error, primal, dual, complementarity);
    double worst = 0.0;
    for (int i = 0; i < m_; ++i) worst = std::max({worst, g_lo_[i] - g_[i], g_[i] - g_hi_[i]});
    result_.constraint_violation = worst;
    result_.x = x_;
    result_.lambda = y_;
    result_.z.setZero(n_);
    xs_->add_multipliers(result_.z);
    for (int i = 0; i < n_; ++i)
      if (fixed_[i]) result_.z[i] = zf_[i];
  }
  if (options_.log) {
    char line[200];
    std::snprintf(line, sizeof line, "IP: %s after %d iterations (%d factorisations): %s, objective %.10e\n", to_string(status),
                  iteration, factorizations_, message, f_);
    *options_.log << line;
  }
  return result_;
}

}  // namespace springbok::solver
