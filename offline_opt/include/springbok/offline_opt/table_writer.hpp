#pragma once
// Writes a take-off solution as a compiled thrust table (C++ source) into
// trajectories/generated/ and regenerates that folder's index. The output depends
// only on its inputs (numbers printed to round-trip exactly), so regenerating gives
// byte-identical files.
#include <string>

#include "springbok/offline_opt/takeoff_analysis.hpp"

namespace springbok::offline_opt {

struct TableProvenanceInfo {
  std::uint64_t leg_config_hash = 0;
  std::uint64_t problem_hash = 0;
  std::string solver, solver_settings, commit;
};

/// The C++ source of table `name` (an identifier) from the refined trajectory.
std::string thrust_table_source(const std::string& name, const model::Model& model, const TakeoffTrajectory& refined,
                                const TakeoffAnalysis& analysis, const TableProvenanceInfo& provenance);
/// The index of every `thrust_*.cpp` in `dir`, sorted by name.
std::string thrust_table_index_source(const std::string& dir);
/// Fingerprint of the take-off settings' values.
std::uint64_t takeoff_settings_hash(const TakeoffSettings& settings);

}  // namespace springbok::offline_opt
