// After set-up and a first solve, a solve allocates nothing. Eigen allocates with
// malloc and std:: containers with operator new: this binary counts both (malloc by
// interposing glibc's allocator; under AddressSanitizer, which owns malloc, only
// operator new is counted).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <new>

#include "springbok/offline_opt/sqp/problem_suite.hpp"
#include "springbok/offline_opt/sqp/sqp.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

#if defined(__SANITIZE_ADDRESS__)
#define SPRINGBOK_COUNT_IN_OPERATOR_NEW 1
#else
#define SPRINGBOK_COUNT_IN_OPERATOR_NEW 0
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t size) {
  ++g_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  ++g_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  ++g_allocations;
  return __libc_realloc(p, size);
}
}
#endif

void* operator new(std::size_t size) {
  if (SPRINGBOK_COUNT_IN_OPERATOR_NEW) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  if (SPRINGBOK_COUNT_IN_OPERATOR_NEW) ++g_allocations;
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace sqp = springbok::offline_opt::sqp;

namespace {

long allocations_during(const std::function<void()>& f) {
  const long before = g_allocations.load();
  f();
  return g_allocations.load() - before;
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

}  // namespace
