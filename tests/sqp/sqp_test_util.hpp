#pragma once
// Shared by the SQP tests: the solver's options from the environment, the relative
// error the published and cross-checked optima are compared by, and the frame of the
// small hand-written NLPs.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "springbok/offline_opt/sqp/nlp.hpp"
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

/// Two free variables and one equality row c(x) = 0: the frame of the small NLPs the
/// tests write by hand (each supplies its functions, derivatives and patterns).
class TwoVariablesOneEqualityNlp : public offline_opt::sqp::Nlp {
 public:
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  void bounds(offline_opt::sqp::Vec xl, offline_opt::sqp::Vec xu, offline_opt::sqp::Vec gl,
              offline_opt::sqp::Vec gu) const override {
    xl.setConstant(-offline_opt::sqp::kInfinity);
    xu.setConstant(offline_opt::sqp::kInfinity);
    gl << 0.0;
    gu << 0.0;
  }
};

}  // namespace springbok::testing
