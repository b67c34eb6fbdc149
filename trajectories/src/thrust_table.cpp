#include "springbok/trajectories/thrust_table.hpp"

#include <cstdio>

namespace springbok::trajectories {

namespace generated {
// Defined in generated/index.cpp, written by the table generator.
extern const ThrustTable* const kThrustTables[];
extern const int kNumThrustTables;
}  // namespace generated

std::span<const ThrustTable* const> thrust_tables() {
  return {generated::kThrustTables, static_cast<std::size_t>(generated::kNumThrustTables)};
}

const ThrustTable* find_thrust_table(std::string_view name) {
  for (const ThrustTable* t : thrust_tables())
    if (name == t->name) return t;
  return nullptr;
}

std::string check_table_leg(const ThrustTable& table, std::uint64_t leg_config_hash) {
  if (table.provenance.leg_config_hash == leg_config_hash) return {};
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "thrust table '%s' was built for another leg (its leg config hash %016llx, this leg's %016llx): "
                "regenerate it with `make tables`",
                table.name, static_cast<unsigned long long>(table.provenance.leg_config_hash),
                static_cast<unsigned long long>(leg_config_hash));
  return buf;
}

}  // namespace springbok::trajectories
