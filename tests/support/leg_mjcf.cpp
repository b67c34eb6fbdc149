#include "leg_mjcf.hpp"

#include <cstring>
#include <sstream>
#include <stdexcept>

namespace springbok::testing {

namespace {
std::string inertial(const model::BodyConfig& b) {
  std::ostringstream os;
  os.precision(17);
  os << "<inertial pos=\"" << b.com_m[0] << " 0 " << b.com_m[1] << "\" mass=\"" << b.mass_kg << "\" diaginertia=\""
     << b.ixx_kgm2 << " " << b.iyy_kgm2 << " " << b.izz_kgm2 << "\"/>";
  return os.str();
}
}  // namespace

std::string leg_mjcf(const model::LegConfig& c, const MjcfOptions& o) {
  auto armature = [&](int j) {
    const auto& a = c.actuators[j];
    return o.rotor_inertia_as_armature ? a.rotor_inertia_kgm2 * a.gear_ratio * a.gear_ratio : 0.0;
  };
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model=\"springbok_leg\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << o.timestep_s << "\" gravity=\"0 0 " << -c.gravity_mps2 << "\" integrator=\"" << o.integrator
    << "\">\n    <flag contact=\"disable\" frictionloss=\"disable\"/>\n  </option>\n"
    << "  <worldbody>\n"
    << "    <body name=\"base\" pos=\"0 0 0\">\n"
    << "      " << inertial(c.base) << "\n"
    << "      <joint name=\"guide\" type=\"slide\" axis=\"0 0 1\" limited=\"false\"/>\n"
    << "      <body name=\"femur\" pos=\"0 0 0\">\n"
    << "        " << inertial(c.femur) << "\n"
    << "        <joint name=\"hip\" type=\"hinge\" axis=\"0 " << c.joints[0].axis_sign << " 0\" limited=\"false\" armature=\""
    << armature(0) << "\"/>\n"
    << "        <body name=\"shin\" pos=\"0 0 " << -c.thigh_length_m << "\">\n"
    << "          " << inertial(c.shin) << "\n"
    << "          <joint name=\"knee\" type=\"hinge\" axis=\"0 " << c.joints[1].axis_sign
    << " 0\" limited=\"false\" armature=\"" << armature(1) << "\"/>\n"
    << "          <site name=\"tip\" pos=\"0 0 " << -c.shank_length_m << "\"/>\n"
    << "        </body>\n      </body>\n    </body>\n  </worldbody>\n"
    << "  <actuator>\n"
    << "    <motor joint=\"hip\" gear=\"1\"/>\n    <motor joint=\"knee\" gear=\"1\"/>\n"
    << "  </actuator>\n</mujoco>\n";
  return x.str();
}

MujocoLeg::MujocoLeg(const model::LegConfig& config, const MjcfOptions& options) {
  const std::string xml = leg_mjcf(config, options);
  // mjVFS is about 2 MB: keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "springbok_leg.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) throw std::runtime_error("mjVFS full");
  const int i = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char err[1000] = "";
  m_ = mj_loadXML(name, vfs.get(), err, sizeof(err));
  mj_deleteVFS(vfs.get());
  if (!m_) throw std::runtime_error(std::string("MuJoCo rejected the leg MJCF: ") + err);
  d_ = mj_makeData(m_);
  tip_site_ = mj_name2id(m_, mjOBJ_SITE, "tip");
  base_body_ = mj_name2id(m_, mjOBJ_BODY, "base");
}

void MujocoLeg::forward(const double* q, const double* v, double tau_hip, double tau_knee) {
  for (int i = 0; i < 3; ++i) {
    d_->qpos[i] = q[i];
    d_->qvel[i] = v[i];
  }
  d_->ctrl[0] = tau_hip;
  d_->ctrl[1] = tau_knee;
  mj_forward(m_, d_);
}

MujocoLeg::~MujocoLeg() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

}  // namespace springbok::testing
