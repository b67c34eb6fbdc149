#pragma once
// Shared by the SQP tests: the solver's options from the environment, the relative
// error the published and cross-checked optima are compared by, and the frame of the
// small hand-written NLPs.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "springbok/solver/nlp.hpp"
#include "springbok/solver/sqp.hpp"

namespace springbok::testing {

/// SQP_LOG=1 prints the iteration log of every solve.
inline solver::SqpOptions options_from_environment() {
  solver::SqpOptions o;
  if (std::getenv("SQP_LOG")) o.log = &std::cerr;
  return o;
}

/// |value - reference| relative to |reference|, absolute below 1.
inline double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::max(1.0, std::abs(reference));
}

/// Two free variables and one equality row c(x) = 0: the frame of the small NLPs the
/// tests write by hand (each supplies its functions, derivatives and patterns).
class TwoVariablesOneEqualityNlp : public solver::Nlp {
 public:
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  void bounds(solver::Vec xl, solver::Vec xu, solver::Vec gl,
              solver::Vec gu) const override {
    xl.setConstant(-solver::kInfinity);
    xu.setConstant(solver::kInfinity);
    gl << 0.0;
    gu << 0.0;
  }
};

}  // namespace springbok::testing
