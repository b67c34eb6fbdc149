#pragma once
// Shared by the SQP tests: the solver's options from the environment and the relative
// error the published and cross-checked optima are compared by.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "springbok/offline_opt/sqp/sqp.hpp"

namespace springbok::testing {

/// SQP_LOG=1 prints the iteration log of every solve.
inline offline_opt::sqp::SqpOptions options_from_environment() {
  offline_opt::sqp::SqpOptions o;
  if (std::getenv("SQP_LOG")) o.log = &std::cerr;
  return o;
}

/// |value - reference| relative to |reference|, absolute below 1.
inline double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::max(1.0, std::abs(reference));
}

}  // namespace springbok::testing
