#include "springbok/problem_suite/problem_suite.hpp"

#include <cmath>
#include <Eigen/LU>
#include <numbers>

#include "springbok/model/autodiff.hpp"

namespace springbok::solver::suite {

namespace ad = springbok::model::ad;
using std::numbers::pi;

namespace {

constexpr double inf = kInfinity;

template <class T> T sq(const T& a) { return a * a; }

// ---- Optimal control: stage functions templated on the scalar, AD for derivatives ----
// Derived supplies cost/dynamics/path of stages k < N; stage N has no control, cost
// or path constraints (terminal conditions are bounds on x_N).
template <class Derived, int NX, int NU, int NP, int NG> class AdOcp : public OcpProblem {
 public:
  static constexpr int NW = NX + NU + NP, NOUT = 1 + NX + NG;
  explicit AdOcp(int stages) : stages_(stages) {}
  int num_stages() const override { return stages_; }
  int num_parameters() const override { return NP; }
  StageDimensions dimensions(int k) const override { return k < stages_ ? StageDimensions{NX, NU, NG} : StageDimensions{NX, 0, 0}; }
  bool evaluate(int k, ConstVec x, ConstVec u, ConstVec p, double& cost, Vec next_state, Vec path) override {
    if (k == stages_) {
      cost = 0.0;
      return true;
    }
    const Eigen::Matrix<double, NOUT, 1> out = stage_outputs(pack(x, u, p));
    cost = out[0];
    next_state = out.template segment<NX>(1);
    path = out.template tail<NG>();
    return true;
  }
  bool evaluate_derivatives(int k, ConstVec x, ConstVec u, ConstVec p, Vec cost_gradient, Mat dynamics_jacobian,
                            Mat path_jacobian) override {
    if (k == stages_) {
      cost_gradient.setZero();
      return true;
    }
    Eigen::Matrix<double, NOUT, 1> y;
    Eigen::Matrix<double, NOUT, NW> J;
    ad::jacobian<NOUT, NW>([this](const auto& w) { return stage_outputs(w); }, pack(x, u, p), y, J);
    cost_gradient = J.row(0).transpose();
    dynamics_jacobian = J.template middleRows<NX>(1);
    path_jacobian = J.template bottomRows<NG>();
    return true;
  }
  bool evaluate_hessian(int k, ConstVec x, ConstVec u, ConstVec p, double cost_weight, ConstVec dynamics_weights,
                        ConstVec path_weights, Mat hessian) override {
    // The combined pass is the one implementation of the Hessian; its first derivatives go unused here.
    Eigen::Matrix<double, NW, 1> cost_gradient;
    Eigen::Matrix<double, NX, NW> dynamics_jacobian;
    Eigen::Matrix<double, NG, NW> path_jacobian;
    return evaluate_derivatives_and_hessian(k, x, u, p, cost_weight, dynamics_weights, path_weights, cost_gradient,
                                            dynamics_jacobian, path_jacobian, hessian);
  }
  bool evaluate_derivatives_and_hessian(int k, ConstVec x, ConstVec u, ConstVec p, double cost_weight, ConstVec dynamics_weights,
                                        ConstVec path_weights, Vec cost_gradient, Mat dynamics_jacobian, Mat path_jacobian,
                                        Mat hessian) override {
    if (k == stages_) {
      cost_gradient.setZero();
      hessian.setZero();
      return true;
    }
    Eigen::Matrix<double, NOUT, 1> w, y;
    w << cost_weight, dynamics_weights, path_weights;
    Eigen::Matrix<double, NOUT, NW> J;
    Eigen::Matrix<double, NW, NW> H;
    ad::jacobian_and_weighted_hessian<NOUT, NW>([this](const auto& v) { return stage_outputs(v); }, pack(x, u, p), w, y, J, H);
    cost_gradient = J.row(0).transpose();
    dynamics_jacobian = J.template middleRows<NX>(1);
    path_jacobian = J.template bottomRows<NG>();
    hessian = H;
    return true;
  }

 protected:
  int stages_;

 private:
  static Eigen::Matrix<double, NW, 1> pack(ConstVec x, ConstVec u, ConstVec p) {
    Eigen::Matrix<double, NW, 1> w;
    w << x, u, p;
    return w;
  }
  // [cost; next state; path] as one vector: one AD pass gives all derivatives.
  template <class W> auto stage_outputs(const W& w) const {
    using S = typename W::Scalar;
    const Eigen::Matrix<S, NX, 1> x = w.template head<NX>();
    const Eigen::Matrix<S, NU, 1> u = w.template segment<NU>(NX);
    const Eigen::Matrix<S, NP, 1> p = w.template tail<NP>();
    const auto& self = static_cast<const Derived&>(*this);
    Eigen::Matrix<S, NOUT, 1> out;
    out[0] = self.cost(x, u, p);
    out.template segment<NX>(1) = self.dynamics(x, u, p);
    out.template tail<NG>() = self.path(x, u, p);
    return out;
  }
};

// Exact zero-order-hold step of the double integrator.
template <class X, class U, class T> Eigen::Matrix<typename X::Scalar, 2, 1> double_integrator_step(const X& x, const U& u, const T& dt) {
  Eigen::Matrix<typename X::Scalar, 2, 1> next;
  next << x[0] + dt * x[1] + 0.5 * dt * dt * u[0], x[1] + dt * u[0];
  return next;
}

class DoubleIntegrator final : public AdOcp<DoubleIntegrator, 2, 1, 0, 0> {
 public:
  DoubleIntegrator(int stages, double u_max) : AdOcp(stages), dt_(1.0 / stages), u_max_(u_max) {}
  std::string name() const override { return "double_integrator_N" + std::to_string(stages_); }
  void stage_bounds(int k, Vec xl, Vec xu, Vec ul, Vec uu, Vec, Vec) const override {
    xl.setConstant(-inf);
    xu.setConstant(inf);
    if (k == 0) xl << 0, 0, xu << 0, 0;
    if (k == stages_) xl << 1, 0, xu << 1, 0;
    ul.setConstant(-u_max_);
    uu.setConstant(u_max_);
  }
  void initial_guess(int k, Vec x, Vec u) const override {
    x << static_cast<double>(k) / stages_, 1.0;
    u.setZero();
  }
  template <class X, class U, class P> typename X::Scalar cost(const X&, const U& u, const P&) const { return 0.5 * dt_ * sq(u[0]); }
  template <class X, class U, class P> auto dynamics(const X& x, const U& u, const P&) const { return double_integrator_step(x, u, dt_); }
  template <class X, class U, class P> auto path(const X&, const U&, const P&) const { return Eigen::Matrix<typename X::Scalar, 0, 1>(); }

 private:
  double dt_, u_max_;
};

class PendulumSwingUp final : public AdOcp<PendulumSwingUp, 2, 1, 0, 0> {
 public:
  PendulumSwingUp(int stages, double horizon_s, double torque_max)
      : AdOcp(stages), horizon_(horizon_s), torque_max_(torque_max), dt_(horizon_s / stages) {}
  std::string name() const override { return "pendulum_swing_up_N" + std::to_string(stages_); }
  void stage_bounds(int k, Vec xl, Vec xu, Vec ul, Vec uu, Vec, Vec) const override {
    xl.setConstant(-inf);
    xu.setConstant(inf);
    if (k == 0) xl << 0, 0, xu << 0, 0;
    if (k == stages_) xl << pi, 0, xu << pi, 0;
    ul.setConstant(-torque_max_);
    uu.setConstant(torque_max_);
  }
  void initial_guess(int k, Vec x, Vec u) const override {
    x << pi * k / stages_, pi / horizon_;
    u.setZero();
  }
  template <class X, class U, class P> typename X::Scalar cost(const X&, const U& u, const P&) const { return 0.5 * dt_ * sq(u[0]); }
  template <class X, class U, class P> auto dynamics(const X& x, const U& u, const P&) const {
    using S = typename X::Scalar;
    // Unit mass and length: theta'' = u - g sin(theta) - b theta'. One RK4 step,
    // written on scalars (nested AutoDiff has no scalar-times-vector).
    auto acceleration = [&](const S& theta, const S& omega) { return S(u[0] - kGravity * sin(theta) - kDamping * omega); };
    const S th = x[0], om = x[1];
    const S a1 = acceleration(th, om);
    const S th2 = th + 0.5 * dt_ * om, om2 = om + 0.5 * dt_ * a1;
    const S a2 = acceleration(th2, om2);
    const S th3 = th + 0.5 * dt_ * om2, om3 = om + 0.5 * dt_ * a2;
    const S a3 = acceleration(th3, om3);
    const S th4 = th + dt_ * om3, om4 = om + dt_ * a3;
    const S a4 = acceleration(th4, om4);
    Eigen::Matrix<S, 2, 1> next;
    next << th + dt_ / 6.0 * (om + 2.0 * om2 + 2.0 * om3 + om4), om + dt_ / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    return next;
  }
  template <class X, class U, class P> auto path(const X&, const U&, const P&) const { return Eigen::Matrix<typename X::Scalar, 0, 1>(); }

 private:
  static constexpr double kGravity = 9.81, kDamping = 0.1;
  double horizon_, torque_max_, dt_;
};

class MinTimeDoubleIntegrator final : public AdOcp<MinTimeDoubleIntegrator, 2, 1, 1, 1> {
 public:
  MinTimeDoubleIntegrator(int stages, double v_max, double energy_weight)
      : AdOcp(stages), v_max_(v_max), energy_weight_(energy_weight) {}
  std::string name() const override { return "min_time_double_integrator_N" + std::to_string(stages_); }
  void stage_bounds(int k, Vec xl, Vec xu, Vec ul, Vec uu, Vec gl, Vec gu) const override {
    xl.setConstant(-inf);
    xu.setConstant(inf);
    if (k == 0) xl << 0, 0, xu << 0, 0;
    if (k == stages_) xl << 1, 0, xu << 1, 0;
    ul.setConstant(-1.0);
    uu.setConstant(1.0);
    gl.setConstant(-inf);
    gu.setConstant(v_max_);
  }
  void parameter_bounds(Vec lo, Vec hi) const override { lo << 0.5, hi << 10.0; }
  void initial_parameters(Vec p) const override { p << 3.0; }
  void initial_guess(int k, Vec x, Vec u) const override {
    x << static_cast<double>(k) / stages_, 0.5 * v_max_;
    u.setZero();
  }
  template <class X, class U, class P> typename X::Scalar cost(const X&, const U& u, const P& p) const {
    const auto dt = p[0] / stages_;
    return dt + energy_weight_ * 0.5 * dt * sq(u[0]);
  }
  template <class X, class U, class P> auto dynamics(const X& x, const U& u, const P& p) const {
    return double_integrator_step(x, u, p[0] / stages_);
  }
  template <class X, class U, class P> auto path(const X& x, const U&, const P&) const {
    return Eigen::Matrix<typename X::Scalar, 1, 1>(x[1]);
  }

 private:
  double v_max_, energy_weight_;
};

}  // namespace

std::unique_ptr<OcpProblem> make_double_integrator(int stages, double u_max) {
  return std::make_unique<DoubleIntegrator>(stages, u_max);
}

double double_integrator_discrete_optimum(int stages) {
  // Stationarity makes u_k = a + b c_k with c_k = N - k - 1/2 (the weight of u_k in
  // x_N); a, b follow from v_N = dt sum u_k = 0 and x_N = dt^2 sum c_k u_k = 1.
  const double dt = 1.0 / stages;
  double sc = 0.0, scc = 0.0;
  for (int k = 0; k < stages; ++k) {
    const double c = stages - k - 0.5;
    sc += c;
    scc += c * c;
  }
  Eigen::Matrix2d A;
  A << stages, sc, dt * dt * sc, dt * dt * scc;
  const Eigen::Vector2d ab = A.partialPivLu().solve(Eigen::Vector2d(0.0, 1.0));
  double cost = 0.0;
  for (int k = 0; k < stages; ++k) cost += 0.5 * dt * sq(ab[0] + ab[1] * (stages - k - 0.5));
  return cost;
}

double double_integrator_continuous_optimum(double u_max) {
  // u = 6 - 12 t unless saturated; then u = sat(c (1/2 - t)), saturated for
  // |1/2 - t| > s1, and x(1) = 1 gives s1^2 = 3 (1/4 - 1/u_max).
  if (u_max >= 6.0) return 6.0;
  const double s1 = std::sqrt(3.0 * (0.25 - 1.0 / u_max));
  return u_max * u_max * (0.5 - 2.0 * s1 / 3.0);
}

std::unique_ptr<OcpProblem> make_pendulum_swing_up(int stages, double horizon_s, double torque_max) {
  return std::make_unique<PendulumSwingUp>(stages, horizon_s, torque_max);
}

std::unique_ptr<OcpProblem> make_min_time_double_integrator(int stages, double v_max, double energy_weight) {
  return std::make_unique<MinTimeDoubleIntegrator>(stages, v_max, energy_weight);
}

}  // namespace springbok::solver::suite
