#include "springbok/sim/sim_config.hpp"

namespace springbok::sim {

using model::Bound;
using model::StrictNode;

SimConfig read_sim_config(const StrictNode& root) {
  SimConfig c;
  const StrictNode integ = root.child("integrator");
  const std::string method = integ.string("method", {"cvode", "arkode_erk"});
  c.integrator.method = method == "cvode" ? IntegratorMethod::kCvode : IntegratorMethod::kArkodeErk;
  c.integrator.erk_table = integ.string("erk_table", {"ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_VERNER_8_5_6",
                                                      "ARKODE_FEHLBERG_13_7_8"});
  c.integrator.relative_tolerance = integ.number_in("relative_tolerance", 1e-14, 1e-3);
  c.integrator.absolute_tolerance_si = integ.number_in("absolute_tolerance_si", 1e-16, 1e-3);
  c.integrator.energy_absolute_tolerance_j = integ.number_in("energy_absolute_tolerance_j", 1e-16, 1e-2);
  c.integrator.adams_max_order = integ.integer("adams_max_order", 1, 12);
  c.integrator.bdf_max_order = integ.integer("bdf_max_order", 1, 5);
  c.integrator.adams_solver =
      integ.string("adams_nonlinear_solver", {"newton", "fixed_point"}) == "newton" ? AdamsSolver::kNewton
                                                                                      : AdamsSolver::kFixedPoint;
  c.integrator.max_steps_per_tick = integ.integer("max_steps_per_tick", 10, 100000000);

  c.control_rate_hz = root.child("control").number_in("rate_hz", 1.0, 1e6);

  const StrictNode contact = root.child("contact");
  c.contact.model = contact.string("model", {"rigid", "compliant"}) == "rigid" ? ContactModel::kRigid
                                                                               : ContactModel::kCompliant;
  const std::string map = contact.string("impact_map", {"coulomb", "sticking", "vertical_impulse"});
  c.contact.impact_map = map == "coulomb"    ? ImpactMap::kCoulomb
                         : map == "sticking" ? ImpactMap::kSticking
                                             : ImpactMap::kVerticalImpulse;
  c.contact.projection_position_tolerance_m = contact.number("projection_position_tolerance_m", Bound::kPositive);
  c.contact.projection_velocity_tolerance_mps = contact.number("projection_velocity_tolerance_mps", Bound::kPositive);
  const StrictNode comp = contact.child("compliant");
  c.contact.compliant.stiffness_n_per_m = comp.number("stiffness_n_per_m", Bound::kPositive);
  c.contact.compliant.damping_ratio = comp.number("damping_ratio", Bound::kNonNegative);
  c.contact.compliant.friction_regularisation_velocity_mps =
      comp.number("friction_regularisation_velocity_mps", Bound::kPositive);

  const StrictNode s = root.child("sensors");
  c.sensors.seed = static_cast<std::uint64_t>(s.integer("seed", 0, 2147483647));
  c.sensors.encoder_resolution_rad = s.number("encoder_resolution_rad", Bound::kNonNegative);
  c.sensors.position_noise_std_rad = s.number("position_noise_std_rad", Bound::kNonNegative);
  c.sensors.velocity_filter_cutoff_hz = s.number("velocity_filter_cutoff_hz", Bound::kPositive);
  c.sensors.velocity_noise_std_rad_per_s = s.number("velocity_noise_std_rad_per_s", Bound::kNonNegative);
  c.sensors.current_resolution_a = s.number("current_resolution_a", Bound::kNonNegative);
  c.sensors.current_noise_std_a = s.number("current_noise_std_a", Bound::kNonNegative);
  c.sensors.missed_reply_probability = s.number_in("missed_reply_probability", 0.0, 1.0);

  c.ground_height_m = root.child("ground").number_in("height_m", -0.5, 0.5);
  c.guide_lower_end_hip_height_m = root.child("guide").number("lower_end_hip_height_m");
  const StrictNode settle = root.child("settle");
  c.settle_velocity_threshold_si = settle.number("velocity_threshold_si", Bound::kPositive);
  c.settle_duration_s = settle.number("duration_s", Bound::kPositive);
  c.max_events = root.integer("max_events", 1, 100000000);
  return c;
}

SimConfig load_sim_config(const std::string& path) {
  const auto doc = model::StrictDocument::from_file(path);
  SimConfig c = model::read_strict(doc, [](const StrictNode& r) { return read_sim_config(r); });
  c.source = path;
  return c;
}

SimConfig parse_sim_config(const std::string& yaml_text, const std::string& name) {
  const auto doc = model::StrictDocument::from_string(yaml_text, name);
  SimConfig c = model::read_strict(doc, [](const StrictNode& r) { return read_sim_config(r); });
  c.source = name;
  return c;
}

const char* to_string(ContactModel m) { return m == ContactModel::kRigid ? "rigid" : "compliant"; }
const char* to_string(ImpactMap m) {
  switch (m) {
    case ImpactMap::kCoulomb: return "coulomb";
    case ImpactMap::kSticking: return "sticking";
    case ImpactMap::kVerticalImpulse: return "vertical_impulse";
  }
  return "?";
}

}  // namespace springbok::sim
