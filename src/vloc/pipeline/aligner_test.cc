// The Aligner's decisions on planted localizations (AlignmentGate): a cold start needs a second
// keyframe's confirmation, a wrong association is rejected and never moves odom_from_map, a
// consistent disagreement of two keyframes in a row relocalizes, repeated failures fall back to
// global localization, and frames tracked while lost only give output poses.

#include "vloc/pipeline/aligner.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vloc::pipeline {
namespace {

constexpr double kDegree = M_PI / 180.0;

// A drive along the odom x axis; the map is the odom frame moved and turned.
class AlignmentGateTest : public ::testing::Test {
 protected:
  const Rigid3d odom_from_map_{ExpSO3(Eigen::Vector3d(0, 0, 0.3)), Eigen::Vector3d(5, -2, 0.1)};

  static Rigid3d CamFromOdom(double x) {
    return Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-x, 0, 0));
  }
  // A localization of the keyframe at `x` in the map, moved by `error_m` along y.
  ImageLocalizationResult Localized(double x, double error_m = 0.0) const {
    ImageLocalizationResult r;
    r.localized = true;
    r.num_inliers = 200;
    const Rigid3d error(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, error_m, 0));
    r.cam_from_map = error * CamFromOdom(x) * odom_from_map_;
    r.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6;
    return r;
  }
  static ImageLocalizationResult NotLocalized() {
    ImageLocalizationResult r;
    r.reason = "too few inliers";
    return r;
  }
  // Starts the gate localized at the true odom_from_map through a confirmed cold start.
  AlignmentGate::Decision Step(AlignmentGate* gate, double x, const ImageLocalizationResult& r,
                               bool keyframe = true) {
    const AlignmentGate::Plan plan = gate->Next(x, current_, generation_);
    last_plan_ = plan;
    AlignmentGate::Decision d = gate->Decide(plan, x, CamFromOdom(x), keyframe, r);
    if (d.reset_odom_from_map) {
      current_ = d.reset_odom_from_map;  // the mapper takes the reset
      ++generation_;
    }
    return d;
  }
  std::optional<Rigid3d> current_;
  uint64_t generation_ = 0;
  AlignmentGate::Plan last_plan_;
};

TEST_F(AlignmentGateTest, ColdStartNeedsASecondKeyframeToConfirm) {
  AlignmentGate gate(AlignerOptions{});
  EXPECT_TRUE(gate.Next(0.0, std::nullopt, 0).global);
  EXPECT_EQ(Step(&gate, 0.0, Localized(0.0)).status, AlignmentStatus::kCandidate);
  EXPECT_FALSE(gate.localized());
  // The next keyframe is predicted from the candidate and agrees: reset to it.
  const AlignmentGate::Decision d = Step(&gate, 1.0, Localized(1.0));
  EXPECT_TRUE(last_plan_.from_candidate);
  EXPECT_EQ(d.status, AlignmentStatus::kReset);
  ASSERT_TRUE(d.reset_odom_from_map.has_value());
  EXPECT_LT((*d.reset_odom_from_map * odom_from_map_.Inverse()).translation.norm(), 1e-9);
  EXPECT_TRUE(gate.localized());
  EXPECT_EQ(gate.relocalizations(), 1);
}

TEST_F(AlignmentGateTest, AnUnconfirmedCandidateIsReplacedNotAccepted) {
  AlignmentGate gate(AlignerOptions{});
  EXPECT_EQ(Step(&gate, 0.0, Localized(0.0, 4.0)).status, AlignmentStatus::kCandidate);  // wrong
  // The next keyframe disagrees by 4 m: it becomes the candidate instead.
  EXPECT_EQ(Step(&gate, 1.0, Localized(1.0)).status, AlignmentStatus::kCandidate);
  EXPECT_FALSE(gate.localized());
  EXPECT_EQ(Step(&gate, 2.0, Localized(2.0)).status, AlignmentStatus::kReset);
  EXPECT_LT((*current_ * odom_from_map_.Inverse()).translation.norm(), 1e-9);
}

TEST_F(AlignmentGateTest, AWrongAssociationIsRejectedAndNeverMovesTheEstimate) {
  AlignmentGate gate(AlignerOptions{});
  Step(&gate, 0.0, Localized(0.0));
  ASSERT_EQ(Step(&gate, 1.0, Localized(1.0)).status, AlignmentStatus::kReset);
  EXPECT_EQ(Step(&gate, 2.0, Localized(2.0, 0.05)).status, AlignmentStatus::kAccepted);
  const AlignmentGate::Decision wrong = Step(&gate, 3.0, Localized(3.0, 2.5));
  EXPECT_EQ(wrong.status, AlignmentStatus::kRejected);
  EXPECT_FALSE(wrong.reset_odom_from_map.has_value());
  EXPECT_GT(wrong.chi2, AlignerOptions{}.gate_chi2);
  EXPECT_NEAR(wrong.correction_m, 2.5, 1e-6);
  EXPECT_NE(wrong.reason.find("disagrees with odom_from_map"), std::string::npos) << wrong.reason;
  // The next keyframe agrees with the estimate again: accepted, no reset.
  EXPECT_EQ(Step(&gate, 4.0, Localized(4.0)).status, AlignmentStatus::kAccepted);
  EXPECT_EQ(gate.rejected(), 1);
  EXPECT_EQ(gate.relocalizations(), 1);
  EXPECT_LT((*current_ * odom_from_map_.Inverse()).translation.norm(), 1e-9);
}

TEST_F(AlignmentGateTest, TwoKeyframesDisagreeingAlikeRelocalize) {
  AlignmentGate gate(AlignerOptions{});
  Step(&gate, 0.0, Localized(0.0));
  Step(&gate, 1.0, Localized(1.0));
  // The estimate was wrong by 2 m (the map moved under it): two keyframes in a row say so.
  EXPECT_EQ(Step(&gate, 2.0, Localized(2.0, 2.0)).status, AlignmentStatus::kRejected);
  const AlignmentGate::Decision d = Step(&gate, 3.0, Localized(3.0, 2.0));
  EXPECT_EQ(d.status, AlignmentStatus::kReset);
  EXPECT_EQ(gate.relocalizations(), 2);
  // The new estimate carries the 2 m.
  EXPECT_NEAR((CamFromOdom(3.0) * *current_ * (CamFromOdom(3.0) * odom_from_map_).Inverse())
                  .translation.norm(),
              2.0, 1e-6);
}

// After the odometry restarts at a guessed pose, its odom_from_map is off; the next keyframes,
// localized from the old estimate as a prediction, are candidates (not rejections, which would
// count as failures and keep the map term away), and the second one that agrees resets it.
TEST_F(AlignmentGateTest, AfterAnOdometryRestartTwoAgreeingKeyframesReset) {
  AlignmentGate gate(AlignerOptions{});
  Step(&gate, 0.0, Localized(0.0));
  ASSERT_EQ(Step(&gate, 1.0, Localized(1.0)).status, AlignmentStatus::kReset);
  gate.OdometryRestarted();
  // The restart moved odom by 1.5 m: the old estimate is the prediction, but not a gate.
  const AlignmentGate::Decision first = Step(&gate, 2.0, Localized(2.0, 1.5));
  EXPECT_TRUE(last_plan_.from_candidate);
  ASSERT_TRUE(last_plan_.odom_from_map.has_value());
  EXPECT_EQ(first.status, AlignmentStatus::kCandidate);
  EXPECT_EQ(gate.rejected(), 0);
  const AlignmentGate::Decision second = Step(&gate, 3.0, Localized(3.0, 1.5));
  EXPECT_EQ(second.status, AlignmentStatus::kReset);
  EXPECT_EQ(second.reason, "odometry restarted: confirmed by a second keyframe");
  // Then the gate holds again, around the new estimate.
  EXPECT_FALSE(gate.Next(4.0, current_, generation_).from_candidate);
  EXPECT_EQ(Step(&gate, 4.0, Localized(4.0, 1.5)).status, AlignmentStatus::kAccepted);
  EXPECT_EQ(Step(&gate, 5.0, Localized(5.0, 4.0)).status, AlignmentStatus::kRejected);
}

// Tracking resumed 3 m off without a restart: the gate rejects, the next localization from the
// old estimate fails; then global localization, and its confirmation resets.
TEST_F(AlignmentGateTest, ARejectionThenAFailureGoesGlobal) {
  AlignmentGate gate(AlignerOptions{});
  Step(&gate, 0.0, Localized(0.0));
  ASSERT_EQ(Step(&gate, 1.0, Localized(1.0)).status, AlignmentStatus::kReset);
  EXPECT_EQ(Step(&gate, 2.0, Localized(2.0, 3.0)).status, AlignmentStatus::kRejected);
  EXPECT_EQ(Step(&gate, 3.0, NotLocalized()).status, AlignmentStatus::kFailed);
  EXPECT_FALSE(last_plan_.global);
  EXPECT_EQ(Step(&gate, 4.0, Localized(4.0, 3.0)).status, AlignmentStatus::kCandidate);
  EXPECT_TRUE(last_plan_.global);
  EXPECT_EQ(Step(&gate, 5.0, Localized(5.0, 3.0)).status, AlignmentStatus::kReset);
}

// After a restart whose guess was far off, the prediction fails once; then global localization.
TEST_F(AlignmentGateTest, AfterAnOdometryRestartAFailedPredictionGoesGlobal) {
  AlignmentGate gate(AlignerOptions{});
  Step(&gate, 0.0, Localized(0.0));
  ASSERT_EQ(Step(&gate, 1.0, Localized(1.0)).status, AlignmentStatus::kReset);
  gate.OdometryRestarted();
  EXPECT_EQ(Step(&gate, 2.0, NotLocalized()).status, AlignmentStatus::kFailed);
  EXPECT_FALSE(last_plan_.global);
  EXPECT_EQ(Step(&gate, 3.0, Localized(3.0, 6.0)).status, AlignmentStatus::kCandidate);
  EXPECT_TRUE(last_plan_.global);
  EXPECT_EQ(Step(&gate, 4.0, Localized(4.0, 6.0)).status, AlignmentStatus::kReset);
  EXPECT_TRUE(last_plan_.from_candidate);
}

TEST_F(AlignmentGateTest, DriftWithinTheAllowanceIsAccepted) {
  AlignerOptions options;
  options.max_seconds_unassociated = 100;  // the test's times are its metres
  AlignmentGate gate(options);
  Step(&gate, 0.0, Localized(0.0));
  Step(&gate, 1.0, Localized(1.0));
  // 20 m later, 0.5 m of drift: within drift_sigma_translation_per_m * 20 m.
  const AlignmentGate::Decision d = Step(&gate, 21.0, Localized(21.0, 0.5));
  EXPECT_EQ(d.status, AlignmentStatus::kAccepted) << d.reason;
  // The same 0.5 m after 1 m of driving is too much.
  EXPECT_EQ(Step(&gate, 22.0, Localized(22.0, 1.5)).status, AlignmentStatus::kRejected);
}

TEST_F(AlignmentGateTest, RepeatedFailuresFallBackToGlobalLocalization) {
  AlignerOptions options;
  options.max_failures = 3;
  AlignmentGate gate(options);
  Step(&gate, 0.0, Localized(0.0));
  Step(&gate, 1.0, Localized(1.0));
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(gate.Next(2.0 + i, current_, generation_).global);
    EXPECT_EQ(Step(&gate, 2.0 + i, NotLocalized()).status, AlignmentStatus::kFailed);
  }
  EXPECT_TRUE(gate.Next(5.0, current_, generation_).global);
  // A global localization is a candidate again until the next keyframe confirms it.
  EXPECT_EQ(Step(&gate, 5.0, Localized(5.0)).status, AlignmentStatus::kCandidate);
  EXPECT_EQ(Step(&gate, 6.0, Localized(6.0)).status, AlignmentStatus::kReset);
}

TEST_F(AlignmentGateTest, LongWithoutAnAcceptedAssociationFallsBackToGlobal) {
  AlignerOptions options;
  options.max_seconds_unassociated = 5.0;
  AlignmentGate gate(options);
  Step(&gate, 0.0, Localized(0.0));
  Step(&gate, 1.0, Localized(1.0));
  EXPECT_FALSE(gate.Next(5.5, current_, generation_).global);
  EXPECT_TRUE(gate.Next(6.5, current_, generation_).global);
}

TEST_F(AlignmentGateTest, LostFramesGiveOutputPosesOnly) {
  AlignmentGate gate(AlignerOptions{});
  Step(&gate, 0.0, Localized(0.0));
  Step(&gate, 1.0, Localized(1.0));
  const AlignmentGate::Decision d = Step(&gate, 2.0, Localized(2.0, 3.0), /*keyframe=*/false);
  EXPECT_EQ(d.status, AlignmentStatus::kFramePose);
  EXPECT_FALSE(d.reset_odom_from_map.has_value());
  EXPECT_EQ(gate.rejected(), 0);
}

TEST_F(AlignmentGateTest, ThePredictionIsTheGatesOwnUntilTheMapperTookTheReset) {
  AlignmentGate gate(AlignerOptions{});
  Step(&gate, 0.0, Localized(0.0));
  Step(&gate, 1.0, Localized(1.0));
  const Rigid3d stale(Eigen::Quaterniond::Identity(), Eigen::Vector3d(9, 9, 9));
  // The mapper's snapshot still has the old generation: the gate predicts from its own value.
  const AlignmentGate::Plan plan = gate.Next(2.0, stale, generation_ - 1);
  ASSERT_TRUE(plan.odom_from_map.has_value());
  EXPECT_LT((*plan.odom_from_map * odom_from_map_.Inverse()).translation.norm(), 1e-9);
  // Once it has it, the mapper's refined value is used.
  EXPECT_LT((*gate.Next(2.0, stale, generation_).odom_from_map * stale.Inverse()).translation.norm(),
            1e-9);
}

TEST(AlignerOptions, InvalidValuesAreRejected) {
  AlignerOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.gate_chi2 = 0;
  EXPECT_FALSE(options.Validate().ok());
  options = AlignerOptions{};
  options.max_failures = 0;
  EXPECT_FALSE(options.Validate().ok());
  options = AlignerOptions{};
  options.drift_sigma_translation_m = -1;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace vloc::pipeline
