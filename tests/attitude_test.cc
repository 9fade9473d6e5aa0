// Attitude conventions of model.md section 3: the quaternion <-> attitude matrix maps,
// alpha, beta, sigma from the states, and the signs a person can check by hand.
#include "problems/hl20/attitude.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "aero/scalar.h"

namespace ttc::hl20 {
namespace {

constexpr double kDeg = kRadPerDeg;

struct Angles {
  double gamma, psi, alpha, beta, sigma;  // rad
};

// The envelope the brief asks for: gamma in [-80, 0], psi in [0, 180], alpha in
// [-10, 30], beta in [-10, 10], sigma in [-80, 80] deg.
Angles RandomAngles(std::mt19937* rng) {
  auto uniform = [rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(*rng);
  };
  return {uniform(-80, 0) * kDeg, uniform(0, 180) * kDeg, uniform(-10, 30) * kDeg,
          uniform(-10, 10) * kDeg, uniform(-80, 80) * kDeg};
}

Eigen::Vector4d RandomUnitQuaternion(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector4d e(n(*rng), n(*rng), n(*rng), n(*rng));
  return e.normalized();
}

// The spec's formula for A(e), written out with vectors instead of entries.
Mat3<double> SpecAttitudeMatrix(const Eigen::Vector4d& e_in) {
  const Eigen::Vector4d e = e_in.normalized();
  const Eigen::Vector3d ev = e.head<3>();
  const double e4 = e(3);
  Mat3<double> cross;
  cross << 0, -ev(2), ev(1), ev(2), 0, -ev(0), -ev(1), ev(0), 0;
  return (e4 * e4 - ev.squaredNorm()) * Mat3<double>::Identity() +
         2.0 * ev * ev.transpose() - 2.0 * e4 * cross;
}

Eigen::Vector4d QuaternionOf(const Angles& a) {
  Eigen::Vector4d e;
  QuaternionFromAngles(a.gamma, a.psi, a.alpha, a.beta, a.sigma, e.data());
  return e;
}

Eigen::Vector3d VelocityNed(double gamma, double psi) {
  return {std::cos(gamma) * std::cos(psi), std::cos(gamma) * std::sin(psi),
          -std::sin(gamma)};
}

TEST(AttitudeTest, ElementaryRotationsAreTheSpecMatrices) {
  const double t = 0.37;
  const double c = std::cos(t), s = std::sin(t);
  Mat3<double> r1, r2, r3;
  r1 << 1, 0, 0, 0, c, s, 0, -s, c;
  r2 << c, 0, -s, 0, 1, 0, s, 0, c;
  r3 << c, s, 0, -s, c, 0, 0, 0, 1;
  EXPECT_TRUE(R1(t).isApprox(r1, 1e-15));
  EXPECT_TRUE(R2(t).isApprox(r2, 1e-15));
  EXPECT_TRUE(R3(t).isApprox(r3, 1e-15));
}

TEST(AttitudeTest, AttitudeMatrixMatchesSpecFormula) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    // Deliberately not unit: A must use e / |e|.
    const Eigen::Vector4d e = RandomUnitQuaternion(&rng) * (0.9 + 0.2 * trial / 1000.0);
    const Mat3<double> a = AttitudeMatrix(e.data());
    ASSERT_TRUE(a.isApprox(SpecAttitudeMatrix(e), 1e-14)) << e.transpose();
  }
}

TEST(AttitudeTest, AttitudeMatrixIsProperOrthonormal) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Vector4d e = RandomUnitQuaternion(&rng) * (trial % 2 ? 1.02 : 0.98);
    const Mat3<double> a = AttitudeMatrix(e.data());
    ASSERT_LT((a * a.transpose() - Mat3<double>::Identity()).cwiseAbs().maxCoeff(),
              1e-14);
    ASSERT_NEAR(a.determinant(), 1.0, 1e-14);
  }
}

TEST(AttitudeTest, AnglesRoundTripThroughQuaternion) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 2000; ++trial) {
    const Angles in = RandomAngles(&rng);
    const Eigen::Vector4d e = QuaternionOf(in);
    SCOPED_TRACE(::testing::Message()
                 << "gamma " << in.gamma / kDeg << " psi " << in.psi / kDeg << " alpha "
                 << in.alpha / kDeg << " beta " << in.beta / kDeg << " sigma "
                 << in.sigma / kDeg);
    ASSERT_NEAR(e.norm(), 1.0, 1e-14);
    ASSERT_GE(e(3), 0.0);
    // The norm is only held in [0.98, 1.02] by a path constraint, so every scale in that
    // band must give the same angles.
    for (double scale : {1.0, 1.02, 0.98}) {
      const Eigen::Vector4d es = scale * e;
      const AerodynamicAngles<double> out = AnglesFromStates(in.gamma, in.psi, es.data());
      ASSERT_NEAR(out.alpha, in.alpha, 1e-12) << "scale " << scale;
      ASSERT_NEAR(out.beta, in.beta, 1e-12) << "scale " << scale;
      ASSERT_NEAR(out.sigma, in.sigma, 1e-12) << "scale " << scale;
    }
  }
}

TEST(AttitudeTest, BodyVelocityHasAlphaBetaComponents) {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 1000; ++trial) {
    const Angles in = RandomAngles(&rng);
    const Eigen::Vector4d e = QuaternionOf(in);
    const double v = 150.0;
    const Eigen::Vector3d uvw =
        AttitudeMatrix(e.data()) * (v * VelocityNed(in.gamma, in.psi));
    const Eigen::Vector3d expected =
        v * Eigen::Vector3d(std::cos(in.alpha) * std::cos(in.beta), std::sin(in.beta),
                            std::sin(in.alpha) * std::cos(in.beta));
    ASSERT_LT((uvw - expected).cwiseAbs().maxCoeff(), 1e-12 * v) << uvw.transpose();
  }
}

TEST(AttitudeTest, WindFrameIsBankedFlightPathFrame) {
  // C_wn = C_wb A must equal R1(sigma) R2(gamma) R3(psi) as a whole matrix, not only in
  // the two entries sigma is read from.
  std::mt19937 rng(15);
  for (int trial = 0; trial < 1000; ++trial) {
    const Angles in = RandomAngles(&rng);
    const Eigen::Vector4d e = QuaternionOf(in);
    const Mat3<double> c_wn = R3(in.beta) * R2(-in.alpha) * AttitudeMatrix(e.data());
    const Mat3<double> expected = R1(in.sigma) * R2(in.gamma) * R3(in.psi);
    ASSERT_LT((c_wn - expected).cwiseAbs().maxCoeff(), 1e-14);
  }
}

void ExpectSameRotation(const Eigen::Vector4d& e, const Eigen::Vector4d& back) {
  // q and -q are the same attitude; the function picks e4 >= 0.
  const double sign = (e.dot(back) < 0) ? -1.0 : 1.0;
  EXPECT_LT((sign * e - back).cwiseAbs().maxCoeff(), 1e-14)
      << e.transpose() << " vs " << back.transpose();
  EXPECT_NEAR(back.norm(), 1.0, 1e-14);
  EXPECT_GE(back(3), 0.0);
}

// A wide Jet goes through AnglesFromStates on a 6-wide one (its own inputs), then the
// chain rule: the same values as the wide evaluation (internal::AnglesFromStatesAt),
// bit for bit, and its derivatives to rounding, with every input depending on several
// directions so that the chain rule's sums are used. (Double values differ from either
// in the last bits: Eigen vectorizes the double 3x3 products.)
TEST(AttitudeTest, WideJetAnglesAreTheWideEvaluationsToRounding) {
  constexpr int kWidth = 24;
  using J = ceres::Jet<double, kWidth>;
  double e0[4];
  QuaternionFromAngles(-0.2, 0.7, 0.21, 0.03, 0.4, e0);
  const double x0[6] = {-0.2, 0.7, e0[0], e0[1], e0[2], e0[3]};
  J in[6];
  for (int i = 0; i < 6; ++i) {
    in[i] = J(x0[i]);
    for (int k = 0; k < kWidth; ++k) in[i].v[k] = ((i * 5 + k * 3) % 7 - 3) * 0.1;
  }
  const AerodynamicAngles<J> narrow = AnglesFromStates(in[0], in[1], in + 2);
  const AerodynamicAngles<J> wide = internal::AnglesFromStatesAt(in[0], in[1], in + 2);
  const J n[3] = {narrow.alpha, narrow.beta, narrow.sigma};
  const J w[3] = {wide.alpha, wide.beta, wide.sigma};
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(n[c].a, w[c].a) << "angle " << c;
    for (int k = 0; k < kWidth; ++k)
      EXPECT_NEAR(n[c].v[k], w[c].v[k], 1e-13 * (1 + std::abs(w[c].v[k])))
          << "angle " << c << ", direction " << k;
  }
  EXPECT_GT(w[1].v.norm(), 0.1);  // the derivatives checked are not all zero
}

TEST(AttitudeTest, QuaternionFromAttitudeMatrixRoundTrips) {
  std::mt19937 rng(16);
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector4d e = RandomUnitQuaternion(&rng);
    Eigen::Vector4d back;
    QuaternionFromAttitudeMatrix(AttitudeMatrix(e.data()), back.data());
    ExpectSameRotation(e, back);
  }
}

TEST(AttitudeTest, QuaternionFromAttitudeMatrixNearHalfTurn) {
  // e4 ~ 0 (rotations by ~180 deg): the trace pivot is useless there, so this is where
  // Shepperd's choice of the largest pivot has to work, for each axis in turn.
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double e4 : {0.0, 1e-12, -1e-12, 1e-8, 1e-4}) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int trial = 0; trial < 50; ++trial) {
        Eigen::Vector3d ev(n(rng), n(rng), n(rng));
        ev(axis) += 10.0 * (ev(axis) < 0 ? -1 : 1);  // that axis dominates
        ev *= std::sqrt(1.0 - e4 * e4) / ev.norm();
        const Eigen::Vector4d e(ev(0), ev(1), ev(2), e4);
        Eigen::Vector4d back;
        QuaternionFromAttitudeMatrix(AttitudeMatrix(e.data()), back.data());
        ExpectSameRotation(e, back);
      }
    }
  }
  // Exact half turns about the axes.
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    e(axis) = 1.0;
    Eigen::Vector4d back;
    QuaternionFromAttitudeMatrix(AttitudeMatrix(e.data()), back.data());
    ExpectSameRotation(e, back);
  }
}

TEST(AttitudeTest, ZeroAnglesGiveIdentityQuaternion) {
  Eigen::Vector4d e;
  QuaternionFromAngles(0, 0, 0, 0, 0, e.data());
  EXPECT_LT((e - Eigen::Vector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(AttitudeMatrix(e.data()).isApprox(Mat3<double>::Identity(), 1e-15));
}

TEST(AttitudeTest, HeadingEastIsQuarterTurnAboutDown) {
  // psi = 90 deg alone: the body nose points east, i.e. +90 deg about NED down.
  Eigen::Vector4d e;
  QuaternionFromAngles(0, 90 * kDeg, 0, 0, 0, e.data());
  const double h = std::sqrt(0.5);
  EXPECT_LT((e - Eigen::Vector4d(0, 0, h, h)).cwiseAbs().maxCoeff(), 1e-15)
      << e.transpose();
  const Mat3<double> a = AttitudeMatrix(e.data());
  // NED east is body x (nose), NED north is body -y (left wing), down stays down.
  EXPECT_LT((a * Eigen::Vector3d(0, 1, 0) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((a * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
  EXPECT_LT((a * Eigen::Vector3d(0, 0, 1) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);
  // Flying east level: no sideslip, no incidence, no bank.
  const AerodynamicAngles<double> out = AnglesFromStates(0.0, 90 * kDeg, e.data());
  EXPECT_NEAR(out.alpha, 0.0, 1e-15);
  EXPECT_NEAR(out.beta, 0.0, 1e-15);
  EXPECT_NEAR(out.sigma, 0.0, 1e-15);
}

TEST(AttitudeTest, PositiveAlphaIsNoseUp) {
  // Level flight north with alpha = 10 deg: the body x axis points above the horizon.
  Eigen::Vector4d e;
  QuaternionFromAngles(0, 0, 10 * kDeg, 0, 0, e.data());
  const Eigen::Vector3d nose_ned =
      AttitudeMatrix(e.data()).transpose() * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR(nose_ned(2), -std::sin(10 * kDeg), 1e-15);  // negative down = up
  EXPECT_NEAR(nose_ned(0), std::cos(10 * kDeg), 1e-15);
}

TEST(AttitudeTest, PositiveBetaIsWindFromTheRight) {
  // Positive beta: the velocity has a positive body y (right wing) component.
  Eigen::Vector4d e;
  QuaternionFromAngles(0, 0, 0, 5 * kDeg, 0, e.data());
  const Eigen::Vector3d v_body = AttitudeMatrix(e.data()) * VelocityNed(0, 0);
  EXPECT_NEAR(v_body(1), std::sin(5 * kDeg), 1e-15);
}

TEST(AttitudeTest, PositiveBankIsRightWingDown) {
  Eigen::Vector4d e;
  QuaternionFromAngles(0, 0, 0, 0, 30 * kDeg, e.data());
  const Mat3<double> a = AttitudeMatrix(e.data());
  // Body axes in NED are the rows of A.
  const Eigen::Vector3d right_wing_ned = a.row(1).transpose();
  const Eigen::Vector3d belly_ned = a.row(2).transpose();
  EXPECT_GT(right_wing_ned(2), 0.0);
  EXPECT_NEAR(right_wing_ned(2), 0.5, 1e-15);
  EXPECT_NEAR(right_wing_ned(1), std::cos(30 * kDeg), 1e-15);
  // The lift direction (minus body z) tilts east, toward increasing psi from north.
  EXPECT_GT(-belly_ned(1), 0.0);
  EXPECT_NEAR(AnglesFromStates(0.0, 0.0, e.data()).sigma, 30 * kDeg, 1e-15);
}

}  // namespace
}  // namespace ttc::hl20
