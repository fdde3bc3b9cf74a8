// The pose graph's pieces on their own: the relative pose factor, square roots of informations, the window's
// covariance to a relative-pose information, and family options as a Ceres loss.
#include <gtest/gtest.h>

#include <random>

#include "lvio/relative_pose_factor.hpp"
#include "lvio_test/tangent_jacobians.hpp"
#include "pose_test_helpers.hpp"
#include "robust_loss.hpp"

namespace {
using namespace lvio;
using test::diagonal_information;
using test::exp_so3;
using test::make_pose;
using test::Matrix12d;

// ---- the factor ----

TEST(RelativePoseFactor, ResidualIsLTimesTheHeaderFormula) {
  const auto Ta = make_pose({0.3, -0.2, 1.0}, {1, 2, 3}), Tb = make_pose({-0.5, 0.1, 2.0}, {4, -1, 0.5});
  const auto Tab = make_pose({0.1, 0.2, 0.9}, {2.5, -3, -2});
  std::mt19937 rng(3);
  std::normal_distribution<double> n;
  Matrix6d L = Matrix6d::NullaryExpr([&](Eigen::Index, Eigen::Index) { return n(rng); });
  const RelativePoseFactor f(Tab, L);
  const auto qa = test::quat_block(Ta), qb = test::quat_block(Tb);
  const auto pa = test::vec_block(Ta.translation()), pb = test::vec_block(Tb.translation());
  const double* params[] = {qa.data(), pa.data(), qb.data(), pb.data()};
  Vector6d r;
  ASSERT_TRUE(f.Evaluate(params, r.data(), nullptr));
  Vector6d e;
  e.head<3>() = Ta.rotation().transpose() * (Tb.translation() - Ta.translation()) - Tab.translation();
  const Eigen::AngleAxisd rot(Tab.rotation().transpose() * Ta.rotation().transpose() * Tb.rotation());
  e.tail<3>() = rot.angle() * rot.axis();
  EXPECT_LT((r - L * e).norm(), 1e-12);
}

TEST(RelativePoseFactor, AnalyticJacobiansMatchNumericOnes) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n;
  auto vec = [&](double s) -> Eigen::Vector3d { return Eigen::Vector3d(n(rng), n(rng), n(rng)) * s; };
  // Near the measurement (the series branch of Jr⁻¹), moderately off, and rotation errors close to π.
  for (double off : {1e-5, 0.3, 2.9}) {
    for (int k = 0; k < 4; ++k) {
      const auto Ta = make_pose(vec(1.0), vec(5.0)), Tab = make_pose(vec(0.5), vec(2.0));
      const Eigen::Vector3d axis = vec(1.0).normalized();
      const Eigen::Isometry3d Tb = Ta * Tab * make_pose(off * axis, vec(0.1));
      Matrix6d L = Matrix6d::NullaryExpr([&](Eigen::Index, Eigen::Index) { return n(rng); });
      const RelativePoseFactor f(Tab, L);
      test::expect_tangent_jacobians_match(f,
                                           {test::quat_block(Ta), test::vec_block(Ta.translation()),
                                            test::quat_block(Tb), test::vec_block(Tb.translation())},
                                           {true, false, true, false});
    }
  }
}

TEST(RelativePoseFactor, CeresQuaternionTangentIsHalfTheRotationVector) {
  // relative_pose_information() documents Σ in φ; Ceres' tangent δ moves q by Exp(2δ).
  const Eigen::Quaterniond q(exp_so3({0.3, -0.4, 1.2}));
  const Eigen::Vector3d delta(0.02, -0.01, 0.03);
  Eigen::Quaterniond moved;
  ceres::EigenQuaternionManifold().Plus(q.coeffs().data(), delta.data(), moved.coeffs().data());
  EXPECT_LT((moved.toRotationMatrix() - exp_so3(2 * delta) * q.toRotationMatrix()).norm(), 1e-12);
}

TEST(SqrtInformation, SquaresBackAndRejectsWhatIsNotAnInformation) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n;
  const Eigen::Matrix<double, 6, 4> A =
      Eigen::Matrix<double, 6, 4>::NullaryExpr([&](Eigen::Index, Eigen::Index) { return n(rng); });
  for (const Matrix6d& info : {Matrix6d(A * A.transpose() + Matrix6d::Identity()), Matrix6d(A * A.transpose())}) {
    const Matrix6d L = sqrt_information(info);  // definite, then rank 4
    EXPECT_LT((L.transpose() * L - info).norm(), 1e-9 * info.norm());
  }
  Matrix6d asym = Matrix6d::Identity();
  asym(0, 1) = 0.5;
  EXPECT_THROW(sqrt_information(asym), std::invalid_argument);
  EXPECT_THROW(sqrt_information(-Matrix6d::Identity()), std::invalid_argument);
  Matrix6d nan = Matrix6d::Identity();
  nan(2, 2) = std::nan("");
  EXPECT_THROW(sqrt_information(nan), std::invalid_argument);
}

// ---- the window's covariance to a relative-pose information ----

TEST(RelativePoseInformation, KnownAnswerWhenOnlyTheNewerPoseIsUncertain) {
  const auto Ta = make_pose({0, 0, 0.7}, {1, 2, 0}), Tb = make_pose({0.2, -0.1, 1.5}, {3, 1, 0.5});
  const Eigen::Vector3d var_phi(1e-4, 4e-4, 9e-4), var_p(0.01, 0.04, 0.09);
  Matrix12d cov = Matrix12d::Zero();
  cov.block<3, 3>(6, 6) = var_phi.asDiagonal();
  cov.block<3, 3>(9, 9) = var_p.asDiagonal();
  const Matrix6d info = relative_pose_information(cov, Ta, Tb);
  Matrix6d expected = Matrix6d::Zero();  // e_p = R_aᵀ δp_b, e_θ = R_bᵀ δφ_b
  expected.block<3, 3>(0, 0) = Ta.rotation().transpose() * var_p.cwiseInverse().asDiagonal() * Ta.rotation();
  expected.block<3, 3>(3, 3) = Tb.rotation().transpose() * var_phi.cwiseInverse().asDiagonal() * Tb.rotation();
  EXPECT_LT((info - expected).norm(), 1e-9 * expected.norm());
}

TEST(RelativePoseInformation, MatchesMonteCarlo) {
  const auto Ta = make_pose({0.3, 0.1, -0.8}, {5, -2, 1}), Tb = make_pose({-0.2, 0.4, 0.9}, {7, 1, 0});
  std::mt19937 rng(13);
  std::normal_distribution<double> n;
  const Matrix12d A = Matrix12d::NullaryExpr([&](Eigen::Index, Eigen::Index) { return 0.01 * n(rng); });
  const Matrix12d cov = A * A.transpose() + 1e-4 * Matrix12d::Identity();
  const Matrix6d info = relative_pose_information(cov, Ta, Tb);
  const Eigen::LLT<Matrix12d> llt(cov);
  const Eigen::Isometry3d Tab = Ta.inverse() * Tb;
  const Eigen::Quaterniond q_ab(Tab.rotation());
  constexpr int kSamples = 20000;
  Matrix6d sample = Matrix6d::Zero();
  for (int k = 0; k < kSamples; ++k) {
    Eigen::Matrix<double, 12, 1> x;
    for (int i = 0; i < 12; ++i) x[i] = n(rng);
    const Eigen::Matrix<double, 12, 1> d = llt.matrixL() * x;
    const Eigen::Quaterniond qa(exp_so3(d.segment<3>(0)) * Ta.rotation()), qb(exp_so3(d.segment<3>(6)) * Tb.rotation());
    const Vector6d e = relative_pose_error(qa, Ta.translation() + d.segment<3>(3), qb,
                                           Tb.translation() + d.segment<3>(9), q_ab, Tab.translation());
    sample += e * e.transpose() / kSamples;
  }
  // Whitened by the helper's information, the sampled covariance is the identity up to sampling noise (~1%).
  const Matrix6d L = sqrt_information(info);
  EXPECT_LT((L * sample * L.transpose() - Matrix6d::Identity()).cwiseAbs().maxCoeff(), 0.05);
}

TEST(RelativePoseInformation, SingularCovarianceFallsBackToTheFloor) {
  const auto Ta = make_pose({0, 0, 0.3}, {0, 0, 0}), Tb = make_pose({0, 0, 0.5}, {1, 0, 0});
  const RelativeInformationFloor floor;
  const Matrix6d none = relative_pose_information(Matrix12d::Zero(), Ta, Tb);
  EXPECT_LT((none - diagonal_information(floor.sigma_translation, floor.sigma_rotation)).norm(), 1e-6 * none.norm());
  // Only b's position uncertain: its directions come back exactly, the rotation ones at the floor.
  Matrix12d cov = Matrix12d::Zero();
  cov.block<3, 3>(9, 9) = 0.04 * Eigen::Matrix3d::Identity();
  const Matrix6d info = relative_pose_information(cov, Ta, Tb);
  EXPECT_LT((info.block<3, 3>(0, 0) - 25 * Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_LT((info.block<3, 3>(3, 3) - Eigen::Matrix3d::Identity() / std::pow(floor.sigma_rotation, 2)).norm(), 1e-3);
  EXPECT_LT((info.block<3, 3>(0, 3)).norm(), 1e-9);
  Matrix12d bad = cov;
  bad(0, 11) = 1;
  EXPECT_THROW(relative_pose_information(bad, Ta, Tb), std::invalid_argument);
}

// ---- family options as a Ceres loss ----

TEST(RobustLoss, FamilyOptionsBecomeWeightTimesKernel) {
  EXPECT_EQ(family_loss({}), nullptr);
  FamilyOptions o;
  o.weight = 2.0;
  o.loss = RobustLoss::Cauchy;
  o.loss_scale = 3.0;
  double rho[3];
  family_loss(o)->Evaluate(16.0, rho);
  EXPECT_NEAR(rho[0], 2.0 * 9.0 * std::log1p(16.0 / 9.0), 1e-12);
  o.loss = RobustLoss::Huber;
  family_loss(o)->Evaluate(16.0, rho);  // beyond the threshold: 2·(2·3·4 − 9)
  EXPECT_NEAR(rho[0], 2.0 * (2 * 3 * 4 - 9), 1e-12);
  o.loss = RobustLoss::None;
  family_loss(o)->Evaluate(16.0, rho);
  EXPECT_NEAR(rho[0], 32.0, 1e-12);
  o.loss_scale = 0;
  EXPECT_NO_THROW(validate_family_options("x", o));  // no kernel, no scale needed
  o.loss = RobustLoss::Huber;
  EXPECT_THROW(validate_family_options("x", o), std::invalid_argument);
}

}  // namespace
