#pragma once
// The general nonlinear program solved by the SQP and by the Ipopt adapter:
//   min f(x)  s.t.  g_lo <= g(x) <= g_hi,  x_lo <= x <= x_hi
// (g_lo == g_hi: an equality). Derivatives are sparse triplets whose patterns are
// declared once; the Hessian is that of the Lagrangian  sigma f + lambda' g, lower
// triangle (row >= col). Duplicate triplets are summed. Bounds with magnitude >= 1e19
// are infinite, as in Ipopt.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace springbok::solver {

using ConstVec = Eigen::Ref<const Eigen::VectorXd>;
using Vec = Eigen::Ref<Eigen::VectorXd>;
using Mat = Eigen::Ref<Eigen::MatrixXd>;

inline constexpr double kInfinity = 1e20;
inline bool is_finite_bound(double b) { return std::abs(b) < 1e19; }

class Nlp {
 public:
  virtual ~Nlp() = default;
  virtual std::string name() const { return "nlp"; }
  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  virtual void bounds(Vec x_lo, Vec x_hi, Vec g_lo, Vec g_hi) const = 0;
  virtual void initial_point(Vec x) const = 0;
  virtual void jacobian_structure(std::vector<int>& rows, std::vector<int>& cols) const = 0;
  virtual void hessian_structure(std::vector<int>& rows, std::vector<int>& cols) const = 0;
  // Evaluations return false when the point is outside the functions' domain.
  virtual bool objective(ConstVec x, double& f) = 0;
  virtual bool gradient(ConstVec x, Vec grad) = 0;
  virtual bool constraints(ConstVec x, Vec g) = 0;
  virtual bool jacobian(ConstVec x, Vec values) = 0;
  virtual bool hessian(ConstVec x, double objective_factor, ConstVec lambda, Vec values) = 0;
};

/// Empty string when `nlp`'s patterns and bounds are consistent, otherwise what is wrong.
std::string validate_nlp(const Nlp& nlp);

}  // namespace springbok::solver
