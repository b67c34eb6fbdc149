#include <gtest/gtest.h>
#include "springbok/model/derivatives.hpp"
#include "springbok/model/leg_config.hpp"
using namespace springbok::model;
TEST(Smoke, Compiles) {
  const Model m = Model::from_config(load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"));
  ForwardDynamicsDerivatives d;
  forward_dynamics_derivatives(m, ContactMode::kStance, Vec3(0.5, 0.3, 0.4), Vec3(0.1, 0.2, 0.3), Vec3(0, 1, 2), d);
  auto H = forward_dynamics_weighted_hessian(m, ContactMode::kStance, Vec3(0.5, 0.3, 0.4), Vec3(0.1, 0.2, 0.3), Vec3(0, 1, 2), Vec3(1,1,1), Vec2(1,1));
  std::cout << d.da_dq << "\n" << H << "\n";
}
