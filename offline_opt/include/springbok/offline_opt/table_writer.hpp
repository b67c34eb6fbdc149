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

/// A table is written only from a solution that meets every constraint and bound at
/// its nodes to this (issue 5: no limit violated by more than 1e-6; solver units, the
/// scaled variables of kTakeoffScale, as TakeoffAnalysis::max_constraint_violation).
inline constexpr double kMaxTableViolation = 1e-6;

/// Empty when `analysis` may become a table, otherwise why not.
std::string table_refusal(const TakeoffAnalysis& analysis);

/// The refined trajectory at every multiple of its stance step (the table's sample
/// period) up to the last one at or before the apex, from the exact between-node
/// trajectory (TakeoffTrajectory::state_at: jerk and yank held over each interval).
/// The stance nodes are samples already; the flight nodes are a free step apart
/// (kRefinedFlightStepRange), so the flight is re-sampled and the last sample lies
/// less than one period before the apex.
TakeoffTrajectory thrust_table_samples(const TakeoffTrajectory& refined);

/// The C++ source of table `name` (an identifier) from the refined trajectory, sampled
/// by thrust_table_samples. Throws std::invalid_argument when table_refusal says no.
std::string thrust_table_source(const std::string& name, const model::Model& model, const TakeoffTrajectory& refined,
                                const TakeoffAnalysis& analysis, const TableProvenanceInfo& provenance);
/// The index of every `thrust_*.cpp` in `dir`, sorted by name.
std::string thrust_table_index_source(const std::string& dir);
/// Fingerprint of the take-off settings' values.
std::uint64_t takeoff_settings_hash(const TakeoffSettings& settings);

}  // namespace springbok::offline_opt
