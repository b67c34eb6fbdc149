// Hock-Schittkowski problems from their standard starting points: our SQP and Ipopt
// must both converge (KKT tolerance 1e-6) to the published optimum, to 1e-6 relative
// (absolute when the optimum is 0).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "springbok/solver_ipopt/ipopt_adapter.hpp"
#include "springbok/problem_suite/problem_suite.hpp"
#include "springbok/solver/sqp.hpp"
#include "sqp_test_util.hpp"

namespace sqp = springbok::solver;

namespace springbok::solver::suite {
// Readable test names in gtest's failure output.
void PrintTo(const HsCase& c, std::ostream* os) { *os << c.name; }
}  // namespace springbok::solver::suite

namespace {

using springbok::testing::options_from_environment;
using springbok::testing::relative_error;

class HockSchittkowski : public ::testing::TestWithParam<sqp::suite::HsCase> {};

TEST_P(HockSchittkowski, SqpReachesPublishedOptimum) {
  const auto& c = GetParam();
  auto nlp = c.make();
  const sqp::SqpResult r = sqp::solve_sqp(*nlp, options_from_environment());
  EXPECT_EQ(r.status, sqp::SqpStatus::converged) << c.name << ": " << r.message;
  EXPECT_LE(r.kkt_error, 1e-6);
  EXPECT_LE(relative_error(r.objective, c.optimum), 1e-6) << c.name << " f = " << r.objective << " published " << c.optimum;
}

TEST_P(HockSchittkowski, IpoptReachesPublishedOptimum) {
  const auto& c = GetParam();
  auto nlp = c.make();
  const sqp::IpoptResult r = sqp::solve_with_ipopt(*nlp);
  EXPECT_TRUE(r.converged) << c.name << ": " << r.message;
  EXPECT_LE(relative_error(r.objective, c.optimum), 1e-6) << c.name << " f = " << r.objective << " published " << c.optimum;
}

INSTANTIATE_TEST_SUITE_P(Suite, HockSchittkowski, ::testing::ValuesIn(sqp::suite::hock_schittkowski()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
