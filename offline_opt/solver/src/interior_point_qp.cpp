#include <algorithm>
#include <cmath>
#include <limits>

#include "springbok/solver/qp.hpp"

namespace springbok::solver {

const char* to_string(QpStatus s) {
  switch (s) {
    case QpStatus::solved: return "solved";
    case QpStatus::infeasible: return "infeasible";
    case QpStatus::iteration_limit: return "iteration_limit";
    case QpStatus::numerical_failure: return "numerical_failure";
  }
  return "?";
}

void InteriorPointQp::Sides::resize(int n) {
  for (Eigen::VectorXd* v : {&lo, &hi, &s_lo, &z_lo, &s_hi, &z_hi, &ds_lo, &dz_lo, &ds_hi, &dz_hi, &r_lo, &r_hi, &rc_lo, &rc_hi,
                             &sigma, &q, &value, &dvalue})
    v->setZero(n);
  has_lo.assign(n, 0);
  has_hi.assign(n, 0);
  active.clear();
  active.reserve(n);
}

// Every loop below runs over the entries with a finite bound side only (`active`);
// the others keep zero slacks, multipliers, residuals and barrier terms throughout.
// In an OCP most rows are exact defects and most states are free, so this skips
// most of the vector work of an IP iteration (pendulum: 100 of 302 variables, 0 rows).
void InteriorPointQp::Sides::collect_active() {
  bool same = true;
  std::size_t count = 0;
  for (Eigen::Index i = 0; i < value.size(); ++i)
    if (has_lo[i] || has_hi[i]) {
      same = same && count < active.size() && active[count] == i;
      ++count;
    }
  if (same && count == active.size()) return;  // as in the last solve: the others are zero already
  active.clear();
  for (Eigen::Index i = 0; i < value.size(); ++i)
    if (has_lo[i] || has_hi[i]) active.push_back(static_cast<int>(i));
  for (Eigen::VectorXd* v : {&s_lo, &z_lo, &s_hi, &z_hi, &ds_lo, &dz_lo, &ds_hi, &dz_hi, &r_lo, &r_hi, &rc_lo, &rc_hi, &sigma, &q})
    for (Eigen::Index i = 0; i < value.size(); ++i)
      if (!has_lo[i] && !has_hi[i]) (*v)[i] = 0.0;
}

void InteriorPointQp::setup(int num_variables, int num_rows) {
  n_ = num_variables;
  m_ = num_rows;
  var_.resize(n_);
  row_.resize(m_);
  exact_row_.assign(m_, 0);
  exact_var_.assign(n_, 0);
  for (Eigen::VectorXd* v : {&d_, &zf_, &z_, &g_, &r_d_, &r_f_, &rhs_d_, &rhs_f_, &dd_, &dzf_, &work_n_}) v->setZero(n_);
  for (Eigen::VectorXd* v : {&y_, &lambda_, &r_e_, &rhs_e_, &dy_, &work_m_}) v->setZero(m_);
}

// Slacks start at the current distance to the bound, at least 1; multipliers at 1.
// Narrow two-sided ranges (fixed variables, relaxed equalities) start at their true
// distances instead, so that their barrier curvature Sigma is large from the first
// Newton step, as the SQP's convexity test assumed.
void InteriorPointQp::initialise(Sides& s) const {
  for (int i : s.active) {
    s.s_lo[i] = s.has_lo[i] ? std::max(s.value[i] - s.lo[i], 1.0) : 0.0;
    s.s_hi[i] = s.has_hi[i] ? std::max(s.hi[i] - s.value[i], 1.0) : 0.0;
    if (s.has_lo[i] && s.has_hi[i] && s.hi[i] - s.lo[i] < 1.0) {
      const bool inside = s.lo[i] < s.value[i] && s.value[i] < s.hi[i];
      s.s_lo[i] = inside ? s.value[i] - s.lo[i] : 0.5 * (s.hi[i] - s.lo[i]);
      s.s_hi[i] = inside ? s.hi[i] - s.value[i] : 0.5 * (s.hi[i] - s.lo[i]);
    }
    s.z_lo[i] = s.has_lo[i] ? 1.0 : 0.0;
    s.z_hi[i] = s.has_hi[i] ? 1.0 : 0.0;
  }
}

void InteriorPointQp::warm_start(Sides& s, double push) const {
  for (int i : s.active) {
    s.s_lo[i] = s.has_lo[i] ? std::max(s.s_lo[i], push) : 0.0;
    s.s_hi[i] = s.has_hi[i] ? std::max(s.s_hi[i], push) : 0.0;
    s.z_lo[i] = s.has_lo[i] ? std::max(s.z_lo[i], push) : 0.0;
    s.z_hi[i] = s.has_hi[i] ? std::max(s.z_hi[i], push) : 0.0;
  }
}

int InteriorPointQp::finite_bound_sides(const Sides& s) const {
  int count = 0;
  for (int i : s.active) count += static_cast<int>(s.has_lo[i]) + static_cast<int>(s.has_hi[i]);
  return count;
}

// Residuals and barrier weights; returns the largest primal residual and adds the
// complementarity products to `complementarity` (one pass instead of four).
double InteriorPointQp::residuals(Sides& s, double& complementarity) const {
  double worst = 0.0, sum = 0.0;
  for (int i : s.active) {
    double sigma = 0.0;
    if (s.has_lo[i]) {
      s.r_lo[i] = s.value[i] - s.s_lo[i] - s.lo[i];
      sigma = s.z_lo[i] / s.s_lo[i];
      sum += s.s_lo[i] * s.z_lo[i];
      worst = std::max(worst, std::abs(s.r_lo[i]));
    }
    if (s.has_hi[i]) {
      s.r_hi[i] = s.value[i] + s.s_hi[i] - s.hi[i];
      sigma += s.z_hi[i] / s.s_hi[i];
      sum += s.s_hi[i] * s.z_hi[i];
      worst = std::max(worst, std::abs(s.r_hi[i]));
    }
    s.sigma[i] = sigma;
  }
  complementarity += sum;
  return worst;
}

// Eliminating ds and dz leaves  C'(Sigma C dd + q)  in the stationarity row.
void InteriorPointQp::condense(Sides& s) const {
  for (int i : s.active)
    s.q[i] = (s.has_hi[i] ? (s.z_hi[i] * s.r_hi[i] - s.rc_hi[i]) / s.s_hi[i] : 0.0) +
             (s.has_lo[i] ? (s.rc_lo[i] + s.z_lo[i] * s.r_lo[i]) / s.s_lo[i] : 0.0);
}

// Slack and multiplier steps from dvalue, and the largest primal (ap) and dual (ad)
// steps that keep them nonnegative (min'd into ap, ad).
void InteriorPointQp::recover(Sides& s, double& ap, double& ad) const {
  for (int i : s.active) {
    if (s.has_lo[i]) {
      s.ds_lo[i] = s.dvalue[i] + s.r_lo[i];
      s.dz_lo[i] = -(s.rc_lo[i] + s.z_lo[i] * s.ds_lo[i]) / s.s_lo[i];
      if (s.ds_lo[i] < 0.0) ap = std::min(ap, -s.s_lo[i] / s.ds_lo[i]);
      if (s.dz_lo[i] < 0.0) ad = std::min(ad, -s.z_lo[i] / s.dz_lo[i]);
    }
    if (s.has_hi[i]) {
      s.ds_hi[i] = -s.dvalue[i] - s.r_hi[i];
      s.dz_hi[i] = -(s.rc_hi[i] + s.z_hi[i] * s.ds_hi[i]) / s.s_hi[i];
      if (s.ds_hi[i] < 0.0) ap = std::min(ap, -s.s_hi[i] / s.ds_hi[i]);
      if (s.dz_hi[i] < 0.0) ad = std::min(ad, -s.z_hi[i] / s.dz_hi[i]);
    }
  }
}

double InteriorPointQp::step_complementarity(const Sides& s, double ap, double ad) const {
  double sum = 0.0;
  for (int i : s.active) {
    if (s.has_lo[i]) sum += (s.s_lo[i] + ap * s.ds_lo[i]) * (s.z_lo[i] + ad * s.dz_lo[i]);
    if (s.has_hi[i]) sum += (s.s_hi[i] + ap * s.ds_hi[i]) * (s.z_hi[i] + ad * s.dz_hi[i]);
  }
  return sum;
}

void InteriorPointQp::predictor_rhs(Sides& s) const {
  for (int i : s.active) {
    s.rc_lo[i] = s.s_lo[i] * s.z_lo[i];
    s.rc_hi[i] = s.s_hi[i] * s.z_hi[i];
  }
}

void InteriorPointQp::corrector_rhs(Sides& s, double target) const {
  for (int i : s.active) {
    s.rc_lo[i] = s.has_lo[i] ? s.s_lo[i] * s.z_lo[i] + s.ds_lo[i] * s.dz_lo[i] - target : 0.0;
    s.rc_hi[i] = s.has_hi[i] ? s.s_hi[i] * s.z_hi[i] + s.ds_hi[i] * s.dz_hi[i] - target : 0.0;
  }
}

void InteriorPointQp::take_step(Sides& s, double a) const {
  for (int i : s.active) {
    if (s.has_lo[i]) s.s_lo[i] += a * s.ds_lo[i], s.z_lo[i] += a * s.dz_lo[i];
    if (s.has_hi[i]) s.s_hi[i] += a * s.ds_hi[i], s.z_hi[i] += a * s.dz_hi[i];
  }
}

void InteriorPointQp::combine_multipliers() {
  for (int i = 0; i < m_; ++i) lambda_[i] = exact_row_[i] ? y_[i] : row_.z_hi[i] - row_.z_lo[i];
  for (int i = 0; i < n_; ++i) z_[i] = exact_var_[i] ? zf_[i] : var_.z_hi[i] - var_.z_lo[i];
}

// Diverging multipliers w with C'w ~ 0 and hi'w_hi - lo'w_lo < 0 prove, by Farkas'
// lemma, that no d satisfies lo <= C d <= hi.
bool InteriorPointQp::farkas_certificate(QpKktSystem& kkt) {
  const double big = std::max(m_ > 0 ? lambda_.lpNorm<Eigen::Infinity>() : 0.0, n_ > 0 ? z_.lpNorm<Eigen::Infinity>() : 0.0);
  if (big < 1e6) return false;
  work_m_ = lambda_ / big;
  kkt.jacobian_transpose_times(work_m_, work_n_);
  work_n_ += z_ / big;
  if (work_n_.lpNorm<Eigen::Infinity>() > 1e-7) return false;
  double value = 0.0;
  auto add = [&](const Sides& s) {
    for (Eigen::Index i = 0; i < s.value.size(); ++i) {
      if (s.has_lo[i]) value -= s.lo[i] * s.z_lo[i] / big;
      if (s.has_hi[i]) value += s.hi[i] * s.z_hi[i] / big;
    }
  };
  add(var_);
  add(row_);
  for (int i = 0; i < m_; ++i)
    if (exact_row_[i]) value += row_.lo[i] * y_[i] / big;
  for (int i = 0; i < n_; ++i)
    if (exact_var_[i]) value += var_.lo[i] * zf_[i] / big;
  return value < -1e-6;
}

QpStatus InteriorPointQp::solve(QpKktSystem& kkt, ConstVec g, ConstVec d_lo, ConstVec d_hi, ConstVec r_lo, ConstVec r_hi,
                                const QpOptions& options) {
  double bound_scale = 1.0;
  auto set_sides = [&](Sides& s, ConstVec lo, ConstVec hi, const std::vector<char>& exact) {
    for (Eigen::Index i = 0; i < lo.size(); ++i) {
      double l = lo[i], h = hi[i];
      s.has_lo[i] = !exact[i] && is_finite_bound(l);
      s.has_hi[i] = !exact[i] && is_finite_bound(h);
      if (exact[i]) l = h = lo[i];
      if (s.has_lo[i] && s.has_hi[i]) {  // no interior when l == h: relax like Ipopt
        const double mid = 0.5 * (l + h), half = options.equality_relaxation * std::max(1.0, std::abs(mid));
        l = std::min(l, mid - half);
        h = std::max(h, mid + half);
      }
      s.lo[i] = l;
      s.hi[i] = h;
      if (s.has_lo[i]) bound_scale = std::max(bound_scale, std::abs(l));
      if (s.has_hi[i]) bound_scale = std::max(bound_scale, std::abs(h));
    }
  };
  for (int i = 0; i < m_; ++i) exact_row_[i] = kkt.row_is_equality(i) ? 1 : 0;
  for (int i = 0; i < n_; ++i) exact_var_[i] = kkt.variable_is_fixed(i) ? 1 : 0;
  set_sides(var_, d_lo, d_hi, exact_var_);
  set_sides(row_, r_lo, r_hi, exact_row_);
  var_.collect_active();
  row_.collect_active();
  // Without inequality rows (e.g. an OCP with only bounds) the row barrier terms vanish
  // and the products with A for them can be skipped: two per pass, ~15% of a QP.
  const bool row_sides = !row_.active.empty();
  for (int i = 0; i < m_; ++i)
    if (exact_row_[i]) bound_scale = std::max(bound_scale, std::abs(r_lo[i]));
  for (int i = 0; i < n_; ++i)
    if (exact_var_[i]) bound_scale = std::max(bound_scale, std::abs(d_lo[i]));
  g_ = g;
  const double g_scale = 1.0 + g_.lpNorm<Eigen::Infinity>();
  d_.setZero();
  var_.value.setZero();
  row_.value.setZero();
  if (options.warm_start_push > 0.0) {
    // The previous QP's slacks are the distances of its solution to its bounds, which
    // after a full SQP step are the new QP's distances at d = 0.
    warm_start(var_, options.warm_start_push);
    warm_start(row_, options.warm_start_push);
  } else {
    y_.setZero();
    zf_.setZero();
    initialise(var_);
    initialise(row_);
  }
  const int count = finite_bound_sides(var_) + finite_bound_sides(row_);
  const double tol = options.tolerance;
  double primal_inf = 0.0;
  bool nearly_solved = false;
  for (iterations_ = 0; iterations_ <= options.max_iterations; ++iterations_) {
    var_.value = d_;
    kkt.jacobian_times(d_, row_.value);
    double complementarity_var = 0.0, complementarity_row = 0.0;
    const double primal_inf_var = residuals(var_, complementarity_var);
    const double primal_inf_row = residuals(row_, complementarity_row);
    combine_multipliers();
    kkt.hessian_times(d_, r_d_);
    r_d_ += g_ + z_;
    kkt.jacobian_transpose_times(lambda_, work_n_);
    r_d_ += work_n_;
    for (int i = 0; i < m_; ++i) r_e_[i] = exact_row_[i] ? row_.value[i] - r_lo[i] : 0.0;
    for (int i = 0; i < n_; ++i) r_f_[i] = exact_var_[i] ? d_[i] - d_lo[i] : 0.0;
    const double mu = count > 0 ? (complementarity_var + complementarity_row) / count : 0.0;
    const double dual_inf = r_d_.lpNorm<Eigen::Infinity>();
    primal_inf = std::max({r_e_.lpNorm<Eigen::Infinity>(), r_f_.lpNorm<Eigen::Infinity>(), primal_inf_var, primal_inf_row});
    if (dual_inf <= tol * g_scale && primal_inf <= tol * bound_scale && mu <= tol) return QpStatus::solved;
    // Rounding floors the residuals once Sigma spans many decades; close is enough then.
    nearly_solved = dual_inf <= 1e3 * tol * g_scale && primal_inf <= 1e3 * tol * bound_scale && mu <= tol;
    if (iterations_ == options.max_iterations) break;
    if (iterations_ > 0 && farkas_certificate(kkt)) return QpStatus::infeasible;
    if (!kkt.factor(var_.sigma, row_.sigma)) return nearly_solved ? QpStatus::solved : QpStatus::numerical_failure;

    // Predictor: the affine-scaling direction.
    predictor_rhs(var_);
    predictor_rhs(row_);
    double ap = 1.0, ad = 1.0, ap_max = 0.0, ad_max = 0.0;
    for (int pass = 0; pass < 2; ++pass) {
      condense(var_);
      condense(row_);
      if (row_sides) {
        kkt.jacobian_transpose_times(row_.q, rhs_d_);
        rhs_d_ = -(r_d_ + var_.q + rhs_d_);
      } else {
        rhs_d_ = -(r_d_ + var_.q);
      }
      rhs_e_ = -r_e_;
      rhs_f_ = -r_f_;
      kkt.solve(rhs_d_, rhs_e_, rhs_f_, dd_, dy_, dzf_);
      if (!dd_.allFinite() || !dy_.allFinite() || !dzf_.allFinite()) return nearly_solved ? QpStatus::solved : QpStatus::numerical_failure;
      var_.dvalue = dd_;
      if (row_sides) kkt.jacobian_times(dd_, row_.dvalue);
      ap_max = ad_max = std::numeric_limits<double>::infinity();
      recover(var_, ap_max, ad_max);
      recover(row_, ap_max, ad_max);
      ap = std::min(1.0, ap_max);
      ad = std::min(1.0, ad_max);
      if (pass == 0 && count > 0) {
        // Corrector: centring by (mu_aff / mu)^3 and the second-order term ds dz.
        const double mu_aff = (step_complementarity(var_, ap, ad) + step_complementarity(row_, ap, ad)) / count;
        const double centring = std::pow(mu_aff / mu, 3);
        corrector_rhs(var_, centring * mu);
        corrector_rhs(row_, centring * mu);
      } else if (pass == 0) {
        break;  // no inequalities: the Newton step solves the QP
      }
    }
    // One step length for primal and dual: the dual residual couples them via H d.
    const double tau = std::max(0.995, 1.0 - mu);
    const double a = std::min(1.0, tau * std::min(ap_max, ad_max));
    d_ += a * dd_;
    y_ += a * dy_;
    zf_ += a * dzf_;
    take_step(var_, a);
    take_step(row_, a);
  }
  combine_multipliers();
  if (nearly_solved) return QpStatus::solved;
  return primal_inf > 1e3 * tol * bound_scale ? QpStatus::infeasible : QpStatus::iteration_limit;
}

}  // namespace springbok::solver
