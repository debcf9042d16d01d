#include <grasp/calibrate/hand_eye_costs.h>

#include <gtest/gtest.h>

#include <grasp/calibrate/hand_eye_problem.h>
#include <grasp/sim/synth_recording.h>

namespace grasp::calibrate::costs {
using namespace sim;
namespace {

// Evaluates a cost function at the given parameter blocks.
std::vector<double> Evaluate(ceres::CostFunction* f, const std::vector<const double*>& blocks) {
  std::vector<double> r(f->num_residuals());
  EXPECT_TRUE(f->Evaluate(blocks.data(), r.data(), nullptr));
  delete f;
  return r;
}

struct Pose {
  double q[4], t[3];
  explicit Pose(const Eigen::Isometry3d& p) {
    const Eigen::Quaterniond e(p.linear());
    for (int i = 0; i < 4; ++i) q[i] = e.coeffs()[i];
    for (int i = 0; i < 3; ++i) t[i] = p.translation()[i];
  }
};

TEST(HandEyeCosts, CornerReprojectionIsZeroAtTheTruthAndScaledBySigma) {
  SynthRecordingOptions o;
  o.corner_noise_px = 0;
  o.robot_noise_mm = 0;
  o.robot_noise_deg = 0;
  o.num_poses = 3;
  const SynthRecording s = MakeSynthRecording(o);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  const CornerObservation& obs = p.corners[1];
  const Pose c(s.base_from_camera), m(s.flange_from_marker);
  const double arm[6] = {0, 0, 0, 0, 0, 0};
  const Eigen::Vector3d p_k = p.marker.CornerInMarker(obs.ids[0]);
  auto r = Evaluate(CornerReprojection::Create(p_k, p.arm_poses[1], &p.camera, obs.pixels[0], 0.5, false),
                    {c.q, c.t, m.q, m.t, arm});
  EXPECT_NEAR(r[0], 0, 1e-6);
  EXPECT_NEAR(r[1], 0, 1e-6);
  // The same corner seen 1 px to the right: -1 px / 0.5 px sigma = -2.
  r = Evaluate(
      CornerReprojection::Create(p_k, p.arm_poses[1], &p.camera, obs.pixels[0] + Eigen::Vector2d(1, 0), 0.5, false),
      {c.q, c.t, m.q, m.t, arm});
  EXPECT_NEAR(r[0], -2, 1e-6);
  // eye_in_hand form (B_i a flange_from_base, kept inverted inside so that the arm's correction acts on
  // base_from_flange): B_i itself is applied, so with no correction the residual is the same.
  r = Evaluate(CornerReprojection::Create(p_k, p.arm_poses[1], &p.camera, obs.pixels[0], 0.5, true),
               {c.q, c.t, m.q, m.t, arm});
  EXPECT_NEAR(r[0], 0, 1e-6);
}

TEST(HandEyeCosts, PriorsAndFacts) {
  const double arm[6] = {0.001, 0, 0, 0, 0.0004, 0};
  auto r = Evaluate(ArmPrior::Create(0.001, 0.0002), {arm});
  EXPECT_DOUBLE_EQ(r[0], 1.0);
  EXPECT_DOUBLE_EQ(r[4], 2.0);
  EXPECT_DOUBLE_EQ(r[5], 0.0);
  // The camera 0.5 m above the base, looking down (identity rotation for simplicity): a point 0.6 m in front of it
  // lies at z = 1.1 m; against a table at z = 1.1 m the residual is 0, at 1.0 m it is 0.1 / sigma.
  Eigen::Isometry3d bc = Eigen::Isometry3d::Identity();
  bc.translation() = Eigen::Vector3d(0, 0, 0.5);
  const Pose c(bc);
  r = Evaluate(TablePointResidual::Create(Eigen::Vector3d(0, 0, 0.6), 1.1, 0.001), {c.q, c.t});
  EXPECT_NEAR(r[0], 0, 1e-9);
  r = Evaluate(TablePointResidual::Create(Eigen::Vector3d(0, 0, 0.6), 1.0, 0.001), {c.q, c.t});
  EXPECT_NEAR(r[0], 100, 1e-6);
  r = Evaluate(TouchedPointResidual::Create(Eigen::Vector3d(0.1, 0, 0.6), Eigen::Vector3d(0.1, 0.002, 1.1), 0.001),
               {c.q, c.t});
  EXPECT_NEAR(r[0], 0, 1e-9);
  EXPECT_NEAR(r[1], -2, 1e-6);
  EXPECT_NEAR(r[2], 0, 1e-9);
}

}  // namespace
}  // namespace grasp::calibrate::costs
