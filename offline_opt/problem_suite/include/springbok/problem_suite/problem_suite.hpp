#pragma once
// The solver's test and benchmark suite: Hock-Schittkowski problems (standard
// starting points, published optima) and optimal-control problems with known
// answers, all with exact derivatives by automatic differentiation.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "springbok/solver/nlp.hpp"
#include "springbok/solver/ocp.hpp"

namespace springbok::solver::suite {

struct HsCase {
  std::string name;
  double optimum;  ///< published optimal objective (Hock & Schittkowski 1981)
  std::function<std::unique_ptr<Nlp>()> make;
};
const std::vector<HsCase>& hock_schittkowski();

/// Rest-to-rest double integrator, position 0 -> 1 in 1 s, cost sum 1/2 u^2 dt,
/// |u| <= u_max, exact zero-order-hold discretisation.
std::unique_ptr<OcpProblem> make_double_integrator(int stages, double u_max);
/// The discrete optimum with no active control bound: u_k is affine in k.
double double_integrator_discrete_optimum(int stages);
/// The continuous optimum with |u| <= u_max (saturated linear control); 6 if u_max >= 6.
double double_integrator_continuous_optimum(double u_max);

/// Pendulum (unit mass and length, g = 9.81, damping 0.1) swung up from hanging at
/// rest to upright at rest in horizon_s with |u| <= torque_max (below m g l = 9.81 it
/// must swing), cost sum 1/2 u^2 dt, RK4 dynamics.
std::unique_ptr<OcpProblem> make_pendulum_swing_up(int stages, double horizon_s = 4.0, double torque_max = 6.0);

/// Minimum time T (a parameter) for the double integrator 0 -> 1 with |u| <= 1 and the
/// path constraint v <= v_max, plus energy_weight * sum 1/2 u^2 dt.
std::unique_ptr<OcpProblem> make_min_time_double_integrator(int stages, double v_max, double energy_weight);

}  // namespace springbok::solver::suite
