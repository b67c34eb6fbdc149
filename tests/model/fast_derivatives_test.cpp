// The fast exact derivatives of the forward dynamics (fast_derivatives.hpp, on the
// generated closed-form terms of leg_terms.hpp) against the nested-dual reference
// (derivatives.hpp) and against fourth-order finite differences, on 1000 random states,
// torques and multipliers for the shipped leg and for a second leg (other masses and
// lengths, 40:1 drives, the knee axis of the other sign); and the committed generated
// code against its generator.
#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "test_leg.hpp"

#include "springbok/model/fast_derivatives.hpp"

namespace springbok::model {
namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Vec5 = Eigen::Matrix<double, 5, 1>;
using Jac = Eigen::Matrix<double, 5, 9>;

// Both paths are exact and differ by rounding only, amplified by the solves (B's
// condition number and, in stance, that of J B^-1 J^T, up to ~1e4 near the straight leg):
// ~1e-16 x 1e4 x a few, ~1e-12 relative to the largest entry (the worst of the 1000
// points is printed). 1e-9 leaves three orders of headroom; a wrong term is an O(1)
// relative error.
constexpr double kRelTol = 1e-9;

double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref) {
  return (a - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff());
}

Model second_leg(bool rotor) {
  return Model::from_config(load_leg_config(SPRINGBOK_CONFIG_DIR "/legs/strong_knee_forward.yaml"),
                            ModelOptions{.rotor_inertia_in_mass_matrix = rotor});
}

std::vector<std::pair<std::string, Model>> legs() {
  std::vector<std::pair<std::string, Model>> out;
  for (bool rotor : {false, true}) {
    out.emplace_back(std::string("awesome_leg") + (rotor ? " (rotor in B)" : ""), testing::shipped_leg(rotor));
    out.emplace_back(std::string("strong_knee_forward") + (rotor ? " (rotor in B)" : ""), second_leg(rotor));
  }
  return out;
}

Jac reference_jacobian(const Model& m, ContactMode mode, const Vec9& x) {
  ForwardDynamicsDerivatives der;
  forward_dynamics_derivatives(m, mode, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), der);
  Jac J;
  J << der.da_dq, der.da_dv, der.da_dtau, der.df_dq, der.df_dv, der.df_dtau;
  return J;
}

TEST(FastDerivatives, TermsEqualTheModelsValues) {
  for (const auto& [name, m] : legs()) {
    const LegTermsParameters p = leg_terms_parameters(m);
    testing::RandomLegStates gen(11);
    for (int trial = 0; trial < 1000; ++trial) {
      const Vec3 q = gen.q(), v = gen.v();
      Data d;
      compute_dynamics_terms<double>(m, q, v, d);
      LegTerms t;
      leg_terms(m, p, q, v, t);
      // Same formulas, other association of the sums: rounding of operands ~1e2.
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(t.h[i].v, d.h[i], 1e-12 * std::max(1.0, d.h.cwiseAbs().maxCoeff())) << name;
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(t.b(i, j).v, d.B(i, j), 1e-13) << name;
      }
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 3; ++j) {
          EXPECT_NEAR(t.J_tip[i][j].v, d.kin.J_tip(i, j), 1e-14) << name;
          EXPECT_NEAR(t.J_com[i][j].v, d.kin.J_com(i, j), 1e-14) << name;
        }
        EXPECT_NEAR(t.Jdot_v_tip[i].v, d.kin.Jdot_v_tip[i], 1e-12) << name;
        EXPECT_NEAR(t.tip_rel[i].v, d.kin.tip[i] - d.kin.hip[i], 1e-14) << name;
        EXPECT_NEAR(t.knee_rel[i].v, d.kin.knee[i] - d.kin.hip[i], 1e-14) << name;
        EXPECT_NEAR(t.com_rel[i].v, d.kin.com[i] - d.kin.hip[i], 1e-14) << name;
      }
    }
  }
}

TEST(FastDerivatives, EqualTheNestedDualsOnAThousandRandomPoints) {
  for (const auto& [name, m] : legs()) {
    const LegTermsParameters p = leg_terms_parameters(m);
    for (ContactMode mode : {ContactMode::kFlight, ContactMode::kStance}) {
      testing::RandomLegStates gen(5);
      std::mt19937_64 rng(7);
      std::uniform_real_distribution<double> mult(-1.0, 1.0);
      double worst_jacobian = 0.0, worst_hessian = 0.0;
      for (int trial = 0; trial < 1000; ++trial) {
        Vec9 x;
        x << gen.q(), gen.v(), gen.tau();
        const Vec3 w_a(mult(rng), mult(rng), mult(rng));
        const Vec2 w_f(mult(rng), mult(rng));
        ForwardDynamicsSecondOrder fast;
        forward_dynamics_second_order(m, p, mode, x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), w_a, w_f, fast);
        const Vec5 y = forward_dynamics_outputs<double>(m, mode, x);
        Vec5 y_fast;
        y_fast << fast.a, fast.contact_force;
        EXPECT_LE(relative_difference(y_fast, y), kRelTol) << name;
        worst_jacobian = std::max(worst_jacobian, relative_difference(fast.jacobian, reference_jacobian(m, mode, x)));
        const Mat9 H = forward_dynamics_weighted_hessian(m, mode, x.segment<3>(0), x.segment<3>(3),
                                                         x.segment<3>(6), w_a, w_f);
        worst_hessian = std::max(worst_hessian, relative_difference(fast.weighted_hessian, H));
      }
      EXPECT_LE(worst_jacobian, kRelTol) << name << (mode == ContactMode::kStance ? " stance" : " flight");
      EXPECT_LE(worst_hessian, kRelTol) << name << (mode == ContactMode::kStance ? " stance" : " flight");
      std::printf("%s %s: worst relative difference to the nested duals: Jacobian %.2e, Hessian %.2e\n", name.c_str(),
                  mode == ContactMode::kStance ? "stance" : "flight", worst_jacobian, worst_hessian);
    }
  }
}

// Fourth-order central differences, f' = (8 (f(x+h) - f(x-h)) - (f(x+2h) - f(x-2h))) / 12h:
// truncation ~ h^4 f^(5) / 30, rounding ~ eps |f| / h. The step (times the entry's scale)
// balances the two: 2e-4 in flight; 5e-5 in stance, whose higher derivatives grow near
// the straight-leg singularity of the contact solve. The worst of 1000 points is then
// ~1e-10 relative to the largest entry (printed), so 1e-9 holds for exact derivatives
// and fails for a wrong term.
template <class F>
Eigen::MatrixXd fourth_order_differences(F&& f, const Vec9& x, double step) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd D(f0.size(), 9);
  for (int i = 0; i < 9; ++i) {
    const double h = step * std::max(1.0, std::abs(x[i]));
    auto at = [&](double k) {
      Vec9 xs = x;
      xs[i] += k * h;
      return Eigen::VectorXd(f(xs));
    };
    D.col(i) = (8.0 * (at(1) - at(-1)) - (at(2) - at(-2))) / (12.0 * h);
  }
  return D;
}

TEST(FastDerivatives, MatchFourthOrderDifferencesOnAThousandRandomPoints) {
  for (const auto& [name, m] : legs()) {
    const LegTermsParameters p = leg_terms_parameters(m);
    for (ContactMode mode : {ContactMode::kFlight, ContactMode::kStance}) {
      testing::RandomLegStates gen(9);
      std::mt19937_64 rng(13);
      std::uniform_real_distribution<double> mult(-1.0, 1.0);
      double worst_jacobian = 0.0, worst_hessian = 0.0;
      for (int trial = 0; trial < 1000; ++trial) {
        Vec9 x;
        x << gen.q(), gen.v(), gen.tau();
        const Vec3 w_a(mult(rng), mult(rng), mult(rng));
        const Vec2 w_f(mult(rng), mult(rng));
        auto fast_at = [&](const Vec9& xx, bool hessian) {
          ForwardDynamicsSecondOrder out;
          forward_dynamics_second_order(m, p, mode, xx.segment<3>(0), xx.segment<3>(3), xx.segment<3>(6), w_a, w_f, out,
                                        hessian);
          return out;
        };
        const ForwardDynamicsSecondOrder fast = fast_at(x, true);
        const double step = mode == ContactMode::kStance ? 5e-5 : 2e-4;
        const Eigen::MatrixXd J_fd = fourth_order_differences(
            [&](const Vec9& xx) { return forward_dynamics_outputs<double>(m, mode, xx); }, x, step);
        Vec5 w;
        w << w_a, w_f;
        const Eigen::MatrixXd H_fd = fourth_order_differences(
            [&](const Vec9& xx) { return Vec9(fast_at(xx, false).jacobian.transpose() * w); }, x, step);
        worst_jacobian = std::max(worst_jacobian, relative_difference(fast.jacobian, J_fd));
        worst_hessian = std::max(worst_hessian, relative_difference(fast.weighted_hessian, H_fd));
      }
      EXPECT_LE(worst_jacobian, kRelTol) << name << (mode == ContactMode::kStance ? " stance" : " flight");
      EXPECT_LE(worst_hessian, kRelTol) << name << (mode == ContactMode::kStance ? " stance" : " flight");
      std::printf("%s %s: worst relative difference to 4th-order differences: Jacobian %.2e, Hessian %.2e\n",
                  name.c_str(), mode == ContactMode::kStance ? "stance" : "flight", worst_jacobian, worst_hessian);
    }
  }
}

std::string without_whitespace(const std::string& s) {
  std::string out;
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c))) out += c;
  return out;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The committed closed form is the generator's output (whitespace aside: the tree's
// formatter may re-indent it).
TEST(FastDerivatives, TheGeneratedTermsAreTheGeneratorsOutput) {
  const std::string out = ::testing::TempDir() + "/leg_terms_generated.cpp";
  const std::string cmd = "python3 " SPRINGBOK_SOURCE_DIR "/scripts/generate_leg_terms.py " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << " (needs python3-sympy: scripts/install-deps.sh)";
  EXPECT_EQ(without_whitespace(read_all(out)),
            without_whitespace(read_all(SPRINGBOK_SOURCE_DIR "/model/src/leg_terms_generated.cpp")))
      << "model/src/leg_terms_generated.cpp is not the output of scripts/generate_leg_terms.py: regenerate it";
}

}  // namespace
}  // namespace springbok::model
