// Prints, as exact hexadecimal floats, what the run-time physics computes on a fixed
// grid of leg states: kinematics, B(q), h(q, v), forward dynamics in flight and
// stance, inverse dynamics, the impact maps, the drive model and battery power, and
// the landing-table lookup. Run on amd64 and, under qemu, on arm64, the two outputs
// must be byte-identical (tests/deploy/CMakeLists.txt); a difference names the first
// quantity and state where the architectures round differently.
//   runtime_bits LEG.yaml
#include <cinttypes>
#include <cstdio>
#include <exception>

#include "springbok/model/actuator.hpp"
#include "springbok/model/battery.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/model/impact.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/trajectories/landing_table.hpp"

namespace {
using namespace springbok;

void print(const char* what, int sample, const double* x, int n) {
  std::printf("%s %d", what, sample);
  for (int i = 0; i < n; ++i) std::printf(" %a", x[i]);
  std::printf("\n");
}

// Evenly spread states over the joints' working range and the speeds of a jump
// (|v| up to 20 rad/s, a fall up to 4 m/s); a Weyl sequence so that no two samples
// share a coordinate and every code path sees many exponents.
double weyl(int i, double irrational, double lo, double hi) {
  const double u = i * irrational - static_cast<long long>(i * irrational);
  return lo + (hi - lo) * u;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: runtime_bits LEG.yaml\n");
    return 2;
  }
  try {
    const model::LegConfig config = model::load_leg_config(argv[1]);
    const model::Model m = model::Model::from_config(config);
    const model::Model m_rotor = model::Model::from_config(config, {.rotor_inertia_in_mass_matrix = true});
    std::printf("leg_config_hash %016" PRIx64 "\n", model::leg_config_hash(config));
    model::Data d;
    constexpr int kSamples = 500;
    for (int i = 0; i < kSamples; ++i) {
      const model::Vec3 q(weyl(i, 0.7548776662466927, 0.2, 0.9), weyl(i, 0.5698402909980532, -1.4, 1.4),
                          weyl(i, 0.4142135623730950, -2.4, -0.1));
      const model::Vec3 v(weyl(i, 0.3247179572447460, -4.0, 2.0), weyl(i, 0.2360679774997897, -20.0, 20.0),
                          weyl(i, 0.1415926535897932, -20.0, 20.0));
      const model::Vec3 tau(0.0, weyl(i, 0.6180339887498949, -60.0, 60.0), weyl(i, 0.7320508075688772, -60.0, 60.0));
      for (const model::Model* mm : {&m, &m_rotor}) {
        model::compute_dynamics_terms(*mm, q, v, d);
        print("tip", i, d.kin.tip.data(), 2);
        print("J_tip", i, d.kin.J_tip.data(), 6);
        print("com", i, d.kin.com.data(), 2);
        print("B", i, d.B.data(), 9);
        print("h", i, d.h.data(), 3);
        model::forward_dynamics_flight(*mm, q, v, tau, d);
        print("a_flight", i, d.a.data(), 3);
        model::forward_dynamics_stance(*mm, q, v, tau, d);
        print("a_stance", i, d.a.data(), 3);
        print("f_stance", i, d.contact_force.data(), 2);
        model::Data d_inverse;
        const model::Vec3 tau_back = model::inverse_dynamics<double>(*mm, q, v, d.a, d.contact_force, d_inverse);
        print("tau_inverse", i, tau_back.data(), 3);
        const double energies[2] = {model::kinetic_energy(*mm, q, v), model::potential_energy(*mm, q)};
        print("energy", i, energies, 2);
        for (const model::ImpactResult& r : {model::impact_sticking(*mm, q, v),
                                             model::impact_coulomb(*mm, q, v, config.friction_coefficient)}) {
          print("impact_v_plus", i, r.v_plus.data(), 3);
          print("impact_impulse", i, r.impulse_ns.data(), 2);
          print("impact_loss", i, &r.energy_lost_j, 1);
        }
      }
      for (int joint = 0; joint < 2; ++joint) {
        const model::ActuatorConfig& a = config.actuators[joint];
        const double iq = model::current_for_torque(m, joint, tau[1 + joint], v[1 + joint], d.a[1 + joint]);
        const double drive[4] = {model::friction_torque(a, v[1 + joint]), iq,
                                 model::torque_for_current(m, joint, iq, v[1 + joint], d.a[1 + joint]),
                                 model::battery_power_w(a, iq, 0.0, v[1 + joint])};
        print("drive", i, drive, 4);
      }
      const model::BusState bus = model::bus_state(config.battery, weyl(i, 0.8284271247461903, -400.0, 400.0));
      const double bus_bits[2] = {bus.voltage_v, bus.current_a};
      print("bus", i, bus_bits, 2);
      const auto& table = trajectories::landing_table();
      trajectories::LandingGains g{};
      if (table.num_entries > 0 &&
          trajectories::lookup_landing(table, table.provenance.leg_config_hash, weyl(i, 0.6823278038280193, 0.5, 3.5),
                                       g) == trajectories::LandingLookup::kOk) {
        print("landing_q", i, g.q_landing_rad, 2);
        print("landing_kp", i, g.kp_nm_per_rad, 2);
        print("landing_kd", i, g.kd_nm_s_per_rad, 2);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "runtime_bits: %s\n", e.what());
    return 1;
  }
  return 0;
}
