#include "springbok/offline_opt/friction_fit.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include "springbok/model/actuator.hpp"
#include "springbok/model/leg_model.hpp"

namespace springbok::offline_opt {

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

ExcitationLog read_excitation_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw model::ConfigError(path, 0, 0, "", "cannot open the excitation log");
  const char* required[] = {"time_s", "q_hip_rad", "q_knee_rad", "iq_hip_a", "iq_knee_a"};
  int column[5] = {-1, -1, -1, -1, -1};
  ExcitationLog log;
  log.source = path;
  std::string line;
  int line_no = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = split_csv(line);
    if (!have_header) {
      for (int c = 0; c < 5; ++c) {
        const auto it = std::find(cells.begin(), cells.end(), required[c]);
        if (it == cells.end())
          throw model::ConfigError(path, line_no, 1, required[c],
                                   "header: expected a column named '" + std::string(required[c]) +
                                       "' (time_s,q_hip_rad,q_knee_rad,iq_hip_a,iq_knee_a)");
        column[c] = static_cast<int>(it - cells.begin());
      }
      have_header = true;
      continue;
    }
    double x[5];
    for (int c = 0; c < 5; ++c) {
      const std::size_t k = static_cast<std::size_t>(column[c]);
      const std::string cell = k < cells.size() ? cells[k] : std::string();
      errno = 0;
      char* end = nullptr;
      x[c] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || errno != 0 || end != cell.c_str() + cell.size() || !std::isfinite(x[c]))
        throw model::ConfigError(path, line_no, column[c] + 1, required[c],
                                 "expected a finite number, got '" + cell + "'");
    }
    if (!log.time_s.empty() && !(x[0] > log.time_s.back()))
      throw model::ConfigError(path, line_no, column[0] + 1, "time_s",
                               "expected time to increase, got " + std::to_string(x[0]) + " after " +
                                   std::to_string(log.time_s.back()));
    log.time_s.push_back(x[0]);
    log.position_rad.push_back({x[1], x[2]});
    log.current_a.push_back({x[3], x[4]});
  }
  if (!have_header) throw model::ConfigError(path, line_no, 0, "", "empty log: expected a header line and samples");
  return log;
}

FrictionFit fit_friction(const model::LegConfig& leg, const ExcitationLog& log, const FrictionFitOptions& o) {
  const int n = static_cast<int>(log.time_s.size());
  const int w = o.half_window_samples;
  if (w < 3) throw std::invalid_argument("friction fit: half_window_samples must be >= 3 (a cubic needs 4 points)");
  if (n < 2 * w + 100)
    throw std::invalid_argument("friction fit: " + log.source + " has " + std::to_string(n) +
                                " samples, expected at least " + std::to_string(2 * w + 100));
  // The rotor inertia is physically in the dynamics; the base is held (v_z = a_z = 0).
  const model::Model m = model::Model::from_config(leg, model::ModelOptions{.rotor_inertia_in_mass_matrix = true});
  std::vector<double> dts(log.time_s.size() - 1);
  for (int i = 0; i + 1 < n; ++i) dts[static_cast<std::size_t>(i)] = log.time_s[i + 1] - log.time_s[i];
  std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
  const double dt = dts[dts.size() / 2];

  // Regressors are model::friction_torque itself with unit coefficients, so the fit
  // uses exactly the model's signh and its smoothing constant.
  std::array<model::ActuatorConfig, 2> unit_static, unit_viscous;
  for (int j = 0; j < 2; ++j) {
    unit_static[j] = unit_viscous[j] = leg.actuators[j];
    unit_static[j].static_friction_nm = 1.0;
    unit_static[j].viscous_friction_nm_s_per_rad = 0.0;
    unit_viscous[j].static_friction_nm = 0.0;
    unit_viscous[j].viscous_friction_nm_s_per_rad = 1.0;
  }
  std::array<std::vector<std::array<double, 3>>, 2> rows;  // (phi_static, phi_viscous, y)
  std::array<double, 2> v_min{0, 0}, v_max{0, 0};
  model::Data d;
  for (int i = w; i < n - w; ++i) {
    // A gap in the log (missed replies left out) wider than half the window again: skip.
    if (log.time_s[i + w] - log.time_s[i - w] > 1.5 * 2 * w * dt) continue;
    // Local cubic in tau = (t - t_i) / h, least squares over the window.
    const double h = w * dt;
    Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
    Eigen::Matrix<double, 4, 2> Atb = Eigen::Matrix<double, 4, 2>::Zero();
    for (int k = i - w; k <= i + w; ++k) {
      const double tau = (log.time_s[k] - log.time_s[i]) / h;
      const Eigen::Vector4d phi(1.0, tau, tau * tau, tau * tau * tau);
      AtA += phi * phi.transpose();
      for (int j = 0; j < 2; ++j) Atb.col(j) += phi * log.position_rad[k][j];
    }
    const Eigen::Matrix<double, 4, 2> c = AtA.ldlt().solve(Atb);
    // The cubic and its derivatives where the current sample applies.
    const double x = -o.current_sample_offset_ticks * (log.time_s[i] - log.time_s[i - 1]) / h;
    model::Vec3 q = model::Vec3::Zero(), v = model::Vec3::Zero(), a = model::Vec3::Zero();
    for (int j = 0; j < 2; ++j) {
      q[j + 1] = c(0, j) + x * (c(1, j) + x * (c(2, j) + x * c(3, j)));
      v[j + 1] = (c(1, j) + x * (2.0 * c(2, j) + 3.0 * x * c(3, j))) / h;
      a[j + 1] = (2.0 * c(2, j) + 6.0 * x * c(3, j)) / (h * h);
    }
    const model::Vec3 tau_rigid = model::inverse_dynamics<double>(m, q, v, a, model::Vec2::Zero(), d);
    for (int j = 0; j < 2; ++j) {
      const double vj = v[j + 1];
      v_min[j] = std::min(v_min[j], vj);
      v_max[j] = std::max(v_max[j], vj);
      if (std::abs(vj) < o.min_speed_rad_per_s) continue;
      const double y = model::drive_reported_torque_nm(m, j, log.current_a[i][j]) - tau_rigid[j + 1];
      rows[j].push_back({model::friction_torque(unit_static[j], vj), model::friction_torque(unit_viscous[j], vj), y});
    }
  }

  FrictionFit fit;
  const char* names[2] = {"hip", "knee"};
  for (int j = 0; j < 2; ++j) {
    // K_fs and K_fd separate only if the joint moved both ways and fast compared with
    // the smoothing (|v| >> 1/k): otherwise signh(k v) and v are nearly collinear.
    const double needed = 10.0 / leg.actuators[j].sign_smoothing_s_per_rad;
    if (v_max[j] < needed || -v_min[j] < needed || rows[j].size() < 100)
      throw std::invalid_argument("friction fit: the " + std::string(names[j]) + " joint moved in [" +
                                  std::to_string(v_min[j]) + ", " + std::to_string(v_max[j]) +
                                  "] rad/s, expected both directions beyond " + std::to_string(needed) +
                                  " rad/s (10 / sign_smoothing) with at least 100 samples above " +
                                  std::to_string(o.min_speed_rad_per_s) + " rad/s");
    const int rn = static_cast<int>(rows[j].size());
    Eigen::MatrixX2d A(rn, 2);
    Eigen::VectorXd y(rn);
    for (int r = 0; r < rn; ++r) {
      A(r, 0) = rows[j][r][0];
      A(r, 1) = rows[j][r][1];
      y[r] = rows[j][r][2];
    }
    const Eigen::Vector2d x = A.colPivHouseholderQr().solve(y);
    const Eigen::VectorXd res = y - A * x;
    const double sigma2 = res.squaredNorm() / std::max(1, rn - 2);
    const Eigen::Matrix2d cov = sigma2 * (A.transpose() * A).inverse();
    JointFrictionFit& f = fit.joints[j];
    f.static_friction_nm = x[0];
    f.viscous_friction_nm_s_per_rad = x[1];
    f.static_std_error_nm = std::sqrt(cov(0, 0));
    f.viscous_std_error_nm_s_per_rad = std::sqrt(cov(1, 1));
    f.residual_rms_nm = std::sqrt(res.squaredNorm() / rn);
    f.samples = rn;
    f.max_speed_rad_per_s = std::max(v_max[j], -v_min[j]);
  }
  return fit;
}

}  // namespace springbok::offline_opt
