#pragma once
// An MJCF of the leg built from the same LegConfig, for MuJoCo as the independent
// reference of the dynamics (tests and benchmarks only). Slide joint for the guide,
// two hinges about y with the config's axis signs; contacts off (the tests compare
// free dynamics; contact is modelled by each side explicitly).
#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "springbok/model/leg_config.hpp"

namespace springbok::testing {

struct MjcfOptions {
  double timestep_s = 1e-4;
  bool rotor_inertia_as_armature = false;  ///< MuJoCo's armature = Ir / eta^2
  std::string integrator = "RK4";
};

std::string leg_mjcf(const model::LegConfig& config, const MjcfOptions& options = {});

/// Owns an mjModel and an mjData loaded from leg_mjcf() through an in-memory VFS.
class MujocoLeg {
 public:
  explicit MujocoLeg(const model::LegConfig& config, const MjcfOptions& options = {});
  ~MujocoLeg();
  MujocoLeg(const MujocoLeg&) = delete;
  MujocoLeg& operator=(const MujocoLeg&) = delete;
  mjModel* m() const { return m_; }
  mjData* d() const { return d_; }
  int tip_site() const { return tip_site_; }
  /// Sets qpos, qvel and the two joint motors' torques, then runs mj_forward.
  void forward(const double* q, const double* v, double tau_hip = 0.0, double tau_knee = 0.0);
  /// The dense 3x3 mass matrix, row-major, of the last forward().
  void full_mass_matrix(double* M) const { mj_fullM(m_, M, d_->qM); }
  int base_body() const { return base_body_; }

 private:
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  int tip_site_ = -1;
  int base_body_ = -1;
};

}  // namespace springbok::testing
