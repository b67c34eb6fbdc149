// Problems a user can get wrong: a clear status and message, never a crash, a hang
// or a silent "converged".
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "springbok/solver_ipopt/ipopt_adapter.hpp"
#include "springbok/problem_suite/problem_suite.hpp"
#include "springbok/solver/sqp.hpp"
#include "sqp_test_util.hpp"

namespace sqp = springbok::solver;

namespace {

// min (x0 - 1)^2 + (x1 - 2)^2  s.t.  c(x) = x0^2 + x1^2 + shift (= 0 or in [lo, hi]);
// flags break one thing at a time.
class SmallNlp : public springbok::testing::TwoVariablesOneEqualityNlp {
 public:
  double shift = -1.0;
  bool jacobian_out_of_range = false, jacobian_size_mismatch = false, hessian_upper = false, nan_objective = false;
  double nan_beyond = std::numeric_limits<double>::infinity();  ///< objective is NaN for x0 > this
  void initial_point(sqp::Vec x) const override { x << 0.5, 0.5; }
  void jacobian_structure(std::vector<int>& r, std::vector<int>& c) const override {
    r = {0, jacobian_out_of_range ? 3 : 0};
    c = {0, 1};
    if (jacobian_size_mismatch) c.push_back(1);
  }
  void hessian_structure(std::vector<int>& r, std::vector<int>& c) const override {
    r = {0, 1};
    c = {0, hessian_upper ? 2 : 1};
  }
  bool objective(sqp::ConstVec x, double& f) override {
    f = (nan_objective || x[0] > nan_beyond) ? std::nan("") : (x[0] - 1) * (x[0] - 1) + (x[1] - 2) * (x[1] - 2);
    return true;
  }
  bool gradient(sqp::ConstVec x, sqp::Vec g) override {
    g << 2 * (x[0] - 1), 2 * (x[1] - 2);
    return true;
  }
  bool constraints(sqp::ConstVec x, sqp::Vec g) override {
    g << x[0] * x[0] + x[1] * x[1] + shift;
    return true;
  }
  bool jacobian(sqp::ConstVec x, sqp::Vec v) override {
    v << 2 * x[0], 2 * x[1];
    return true;
  }
  bool hessian(sqp::ConstVec, double s, sqp::ConstVec l, sqp::Vec v) override {
    v << 2 * s + 2 * l[0], 2 * s + 2 * l[0];
    return true;
  }
};

bool mentions(const std::string& message, const std::string& word) { return message.find(word) != std::string::npos; }

TEST(BadInput, ReferenceProblemConverges) {
  SmallNlp nlp;  // the unbroken problem: projection of (1, 2) on the unit circle
  const sqp::SqpResult r = sqp::solve_sqp(nlp);
  ASSERT_EQ(r.status, sqp::SqpStatus::converged) << r.message;
  EXPECT_NEAR(r.x[0], 1.0 / std::sqrt(5.0), 1e-7);
  EXPECT_NEAR(r.x[1], 2.0 / std::sqrt(5.0), 1e-7);
}

TEST(BadInput, JacobianEntryOutsideDimensions) {
  SmallNlp nlp;
  nlp.jacobian_out_of_range = true;
  const sqp::SqpResult r = sqp::solve_sqp(nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::invalid_problem);
  EXPECT_TRUE(mentions(r.message, "Jacobian entry 1")) << r.message;
  EXPECT_FALSE(sqp::solve_with_ipopt(nlp).converged);
}

TEST(BadInput, JacobianPatternSizesDiffer) {
  SmallNlp nlp;
  nlp.jacobian_size_mismatch = true;
  const sqp::SqpResult r = sqp::solve_sqp(nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::invalid_problem);
  EXPECT_TRUE(mentions(r.message, "Jacobian pattern has 2 rows but 3 columns")) << r.message;
}

TEST(BadInput, HessianEntryAboveDiagonal) {
  SmallNlp nlp;
  nlp.hessian_upper = true;
  const sqp::SqpResult r = sqp::solve_sqp(nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::invalid_problem);
  EXPECT_TRUE(mentions(r.message, "lower triangle")) << r.message;
}

TEST(BadInput, NanObjectiveAtStart) {
  SmallNlp nlp;
  nlp.nan_objective = true;
  const sqp::SqpResult r = sqp::solve_sqp(nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::numerical_failure);
  EXPECT_TRUE(mentions(r.message, "not finite at the starting point")) << r.message;
}

TEST(BadInput, NanAtTrialPointsIsBacktrackedOver) {
  SmallNlp nlp;
  nlp.nan_beyond = 0.8;  // the first full step overshoots into the NaN region; the solution x0 = 0.447 is not in it
  const sqp::SqpResult r = sqp::solve_sqp(nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::converged) << r.message;
  EXPECT_NEAR(r.x[0], 1.0 / std::sqrt(5.0), 1e-7);
}

TEST(BadInput, LocallyInfeasibleProblemReportsInfeasible) {
  SmallNlp nlp;
  nlp.shift = 1.0;  // x0^2 + x1^2 + 1 = 0 has no solution
  const sqp::SqpResult r = sqp::solve_sqp(nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::infeasible) << r.message;
  EXPECT_GE(r.constraint_violation, 0.99);
}

TEST(BadInput, InfeasibleWithoutRestorationReportsInfeasible) {
  SmallNlp nlp;
  nlp.shift = 1.0;
  sqp::SqpOptions options;
  options.restoration = false;
  const sqp::SqpResult r = sqp::solve_sqp(nlp, options);
  EXPECT_NE(r.status, sqp::SqpStatus::converged);
  EXPECT_NE(r.status, sqp::SqpStatus::acceptable);
  EXPECT_FALSE(r.message.empty());
}

TEST(BadInput, IterationLimitIsReported) {
  SmallNlp nlp;
  sqp::SqpOptions options;
  options.max_iterations = 1;
  const sqp::SqpResult r = sqp::solve_sqp(nlp, options);
  EXPECT_EQ(r.status, sqp::SqpStatus::iteration_limit);
  EXPECT_EQ(r.iterations, 1);
}

TEST(BadInput, WarmStartOfWrongSize) {
  SmallNlp nlp;
  sqp::GeneralModel model(nlp);
  sqp::SqpSolver solver(model);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
  const sqp::SqpResult& r = solver.solve({&x, nullptr, nullptr});
  EXPECT_EQ(r.status, sqp::SqpStatus::invalid_problem);
  EXPECT_TRUE(mentions(r.message, "warm start")) << r.message;
}

class EmptyStageOcp final : public sqp::OcpProblem {
 public:
  int num_stages() const override { return 3; }
  sqp::StageDimensions dimensions(int k) const override { return k == 2 ? sqp::StageDimensions{0, 0, 0} : sqp::StageDimensions{1, 1, 0}; }
  void stage_bounds(int, sqp::Vec, sqp::Vec, sqp::Vec, sqp::Vec, sqp::Vec, sqp::Vec) const override {}
  void initial_guess(int, sqp::Vec, sqp::Vec) const override {}
  bool evaluate(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, double&, sqp::Vec, sqp::Vec) override { return true; }
  bool evaluate_derivatives(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, sqp::Vec, sqp::Mat, sqp::Mat) override { return true; }
  bool evaluate_hessian(int, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, double, sqp::ConstVec, sqp::ConstVec, sqp::Mat) override {
    return true;
  }
};

TEST(BadInput, OcpStageWithoutVariables) {
  EmptyStageOcp ocp;
  const sqp::SqpResult r = sqp::solve_sqp(ocp);
  EXPECT_EQ(r.status, sqp::SqpStatus::invalid_problem);
  EXPECT_TRUE(mentions(r.message, "stage 2")) << r.message;
}

// x_{k+1} = x_k + u_k, cost u_k^2, with stage 1's state bounds crossed (lower 1 above
// upper -1), as a take-off or landing margin beyond half a joint's range makes them.
// Such bounds used to reach the restoration phase, whose problem (the same bounds) was
// refused by its own set-up, and the solver then read its empty result (exit 139).
class CrossedBoundsOcp final : public sqp::OcpProblem {
 public:
  int evaluations = 0;
  int num_stages() const override { return 2; }
  sqp::StageDimensions dimensions(int k) const override { return {1, k < 2 ? 1 : 0, 0}; }
  void stage_bounds(int k, sqp::Vec x_lo, sqp::Vec x_hi, sqp::Vec u_lo, sqp::Vec u_hi, sqp::Vec, sqp::Vec) const override {
    x_lo.setConstant(k == 1 ? 1.0 : -10.0);
    x_hi.setConstant(k == 1 ? -1.0 : 10.0);
    u_lo.setConstant(-10.0);
    u_hi.setConstant(10.0);
  }
  void initial_guess(int, sqp::Vec x, sqp::Vec u) const override {
    x.setZero();
    u.setZero();
  }
  bool evaluate(int, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec, double& cost, sqp::Vec next, sqp::Vec) override {
    ++evaluations;
    cost = u.size() > 0 ? u[0] * u[0] : 0.0;
    if (u.size() > 0) next[0] = x[0] + u[0];
    return true;
  }
  bool evaluate_derivatives(int, sqp::ConstVec, sqp::ConstVec u, sqp::ConstVec, sqp::Vec grad, sqp::Mat dyn, sqp::Mat) override {
    ++evaluations;
    grad.setZero();
    if (u.size() > 0) grad[1] = 2 * u[0], dyn << 1.0, 1.0;
    return true;
  }
  bool evaluate_hessian(int, sqp::ConstVec, sqp::ConstVec u, sqp::ConstVec, double w, sqp::ConstVec, sqp::ConstVec,
                        sqp::Mat h) override {
    ++evaluations;
    h.setZero();
    if (u.size() > 0) h(1, 1) = 2 * w;
    return true;
  }
};

TEST(BadInput, CrossedOcpBoundsAreRefusedBeforeAnyEvaluationNamingTheStage) {
  CrossedBoundsOcp ocp;
  const sqp::SqpResult r = sqp::solve_sqp(ocp);
  EXPECT_EQ(r.status, sqp::SqpStatus::invalid_problem) << r.message;
  EXPECT_TRUE(mentions(r.message, "stage 1 state 0 has lower bound 1 above upper bound -1")) << r.message;
  EXPECT_EQ(ocp.evaluations, 0);
}

}  // namespace
