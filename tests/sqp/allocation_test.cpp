// After set-up and a first solve, a solve allocates nothing. Eigen allocates with
// malloc and std:: containers with operator new: the counting allocator of
// tests/support counts both (only operator new under AddressSanitizer, which owns malloc).
#include <gtest/gtest.h>

#include <functional>

#include "counting_allocator.hpp"
#include "springbok/offline_opt/landing.hpp"
#include "springbok/problem_suite/problem_suite.hpp"
#include "springbok/solver/sqp.hpp"
#include "springbok/offline_opt/takeoff.hpp"
#include "test_leg.hpp"

namespace sqp = springbok::solver;

namespace {

long allocations_during(const std::function<void()>& f) {
  springbok::testing::reset_allocations();
  springbok::testing::count_allocations(true);
  f();
  springbok::testing::count_allocations(false);
  return springbok::testing::allocations();
}

TEST(Allocation, GeneralPathSolveAllocatesNothingAfterSetUp) {
  for (const char* name : {"HS71", "HS118", "HS100"}) {
    std::unique_ptr<sqp::Nlp> nlp;
    for (const auto& c : sqp::suite::hock_schittkowski())
      if (c.name == name) nlp = c.make();
    sqp::GeneralModel model(*nlp);
    sqp::SqpSolver solver(model);
    ASSERT_EQ(solver.solve().status, sqp::SqpStatus::converged);  // warm-up
    sqp::SqpStatus status{};
    EXPECT_EQ(allocations_during([&] { status = solver.solve().status; }), 0) << name;
    EXPECT_EQ(status, sqp::SqpStatus::converged);
  }
}

TEST(Allocation, RiccatiPathSolveAllocatesNothingAfterSetUp) {
  auto ocp = sqp::suite::make_min_time_double_integrator(100, 0.8, 0.1);
  sqp::OcpModel model(*ocp);
  sqp::SqpSolver solver(model);
  ASSERT_EQ(solver.solve().status, sqp::SqpStatus::converged);
  sqp::SqpStatus status{};
  EXPECT_EQ(allocations_during([&] { status = solver.solve().status; }), 0);
  EXPECT_EQ(status, sqp::SqpStatus::converged);
  // A warm start, as the 1 kHz refinement will use it.
  const Eigen::VectorXd x = solver.result().x, lambda = solver.result().lambda, z = solver.result().z;
  EXPECT_EQ(allocations_during([&] { status = solver.solve({&x, &lambda, &z}).status; }), 0);
  EXPECT_EQ(status, sqp::SqpStatus::converged);
}

TEST(Allocation, PendulumOnRiccatiPath) {
  auto ocp = sqp::suite::make_pendulum_swing_up(100);
  sqp::OcpModel model(*ocp);
  sqp::SqpSolver solver(model);
  ASSERT_EQ(solver.solve().status, sqp::SqpStatus::converged);
  EXPECT_EQ(allocations_during([&] { solver.solve(); }), 0);
}

// A converged solve, then the same solve again counted: no allocation, and the same
// path (status and iterations: nothing carried over between solves).
void expect_a_second_solve_allocates_nothing(sqp::SqpSolver& solver) {
  const sqp::SqpResult first = solver.solve();
  ASSERT_EQ(first.status, sqp::SqpStatus::converged);
  const int iterations = first.iterations;
  sqp::SqpStatus status{};
  int again = 0;
  EXPECT_EQ(allocations_during([&] {
              const sqp::SqpResult& r = solver.solve();
              status = r.status, again = r.iterations;
            }),
            0);
  EXPECT_EQ(status, sqp::SqpStatus::converged);
  EXPECT_EQ(again, iterations);
}

// The product problems on the Riccati path: the CI take-off (its coarse solve passes
// through the restoration phase, the general sparse path on the elastic NLP, created
// on first use) and the landing at the paper's 2.7 m/s, as sqp_bench solves them.
TEST(Allocation, TakeoffCiCoarseOnRiccatiPath) {
  namespace oo = springbok::offline_opt;
  const springbok::model::Model leg = springbok::testing::shipped_leg();
  const oo::TakeoffSettings s = oo::load_takeoff_settings(SPRINGBOK_SOURCE_DIR "/tests/offline_opt/takeoff_ci.yaml");
  oo::TakeoffOcp ocp(leg, s, s.stance_intervals, s.flight_intervals);
  sqp::OcpModel model(ocp);
  sqp::SqpOptions o;
  o.tolerance = s.tolerance;
  o.max_iterations = s.max_iterations;
  sqp::SqpSolver solver(model, o);
  expect_a_second_solve_allocates_nothing(solver);
}

TEST(Allocation, Landing2p7OnRiccatiPath) {
  namespace oo = springbok::offline_opt;
  const springbok::model::Model leg = springbok::testing::shipped_leg(/*rotor_inertia_in_mass_matrix=*/true);
  const oo::LandingSettings s = oo::load_landing_settings(SPRINGBOK_CONFIG_DIR "/landing.yaml");
  oo::LandingOcp ocp(leg, s, 2.7);
  ocp.set_start(s.starts.front().gains);
  sqp::OcpModel model(ocp);
  sqp::SqpSolver solver(model);
  expect_a_second_solve_allocates_nothing(solver);
}

}  // namespace
