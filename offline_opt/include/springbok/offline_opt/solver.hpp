#pragma once
// The in-house solver (springbok::solver) as offline_opt's leg problems name it: sqp::.
#include "springbok/solver/nlp.hpp"
#include "springbok/solver/ocp.hpp"

namespace springbok::offline_opt {
namespace sqp = springbok::solver;
}  // namespace springbok::offline_opt
