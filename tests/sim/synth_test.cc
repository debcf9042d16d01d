#include <grasp/sim/synth.h>

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <grasp/core/camera_io.h>
#include <grasp/core/math.h>
#include <grasp/detect/dataset.h>
#include <grasp/sim/synth_io.h>
#include "tests/synth_fixtures.h"
#include "tests/test_util.h"

namespace grasp {
namespace {

using Eigen::Vector3d;
using test::TempDir;

sim::SynthScene TopDownScene() { return test::CameraAboveTable(); }

sim::SynthObject BoxObject(double l, double w, double h, double yaw, int id) {
  return test::BoxOnTable(l, w, h, yaw, 0, 0, id);
}

TEST(Synth, BoxFamilyIsAcrossItsWidth) {
  sim::SynthScene s = TopDownScene();
  s.objects.push_back(BoxObject(0.08, 0.015, 0.03, 0.4, 1));
  GripperModel g;
  sim::ComputeGraspFamilies(&s.objects, g);
  ASSERT_EQ(s.objects[0].families.size(), 1u);  // only across the 15 mm width; 80 mm is wider than the gripper
  const sim::GraspFamily& f = s.objects[0].families[0];
  EXPECT_EQ(f.type, sim::GraspFamily::Type::kParallel);
  EXPECT_NEAR(f.width_m, 0.015, 1e-12);
  const Vector3d across(-std::sin(0.4), std::cos(0.4), 0);
  EXPECT_NEAR(std::fabs(f.closing_axis.dot(across)), 1.0, 1e-12);
  // The centre slides along the long axis, nearly its whole length less the plate.
  EXPECT_NEAR((f.center_to_m - f.center_from_m).norm(), 0.08 - g.plate_size_m, 1e-9);
  EXPECT_NEAR(f.grasp_height_m, 0.03 - g.finger_depth_m, 1e-12);

  // A box wider than the gripper in both directions has no family.
  sim::SynthScene wide = TopDownScene();
  wide.objects.push_back(BoxObject(0.06, 0.04, 0.03, 0, 2));
  sim::ComputeGraspFamilies(&wide.objects, g);
  EXPECT_TRUE(wide.objects[0].families.empty());
}

TEST(Synth, NeighbourBlocksTheJaws) {
  sim::SynthScene s = TopDownScene();
  s.objects.push_back(BoxObject(0.08, 0.015, 0.03, 0, 1));
  sim::SynthObject wall = BoxObject(0.2, 0.01, 0.05, 0, 2);  // a wall 12.5 mm beside the box's face, full length
  wall.primitives[0].table_from_primitive.translation() = Vector3d(0, 0.0075 + 0.005 + 0.005, 0.025);
  s.objects.push_back(wall);
  sim::ComputeGraspFamilies(&s.objects, GripperModel{});
  EXPECT_TRUE(s.objects[0].families.empty());  // the jaw on the wall's side has no room
}

TEST(Synth, RenderedDepthIsExactGeometry) {
  sim::SynthScene s = TopDownScene();
  s.objects.push_back(BoxObject(0.08, 0.015, 0.03, 0.4, 1));
  const sim::RenderedScene r = sim::RenderScene(s, sim::SynthOptions{});
  const Intrinsics& K = s.intrinsics;
  // Centre pixel: the box top, 0.47 m away.
  EXPECT_NEAR(r.depth_true_m.at<float>(240, 320), 0.47f, 1e-6);
  EXPECT_EQ(r.object_index.at<int>(240, 320), 0);
  // Every pixel back-projects onto the table plane or the box surface.
  const Eigen::Isometry3d& T = s.table_from_camera;
  int checked = 0;
  for (int v = 0; v < K.height; v += 7)
    for (int u = 0; u < K.width; u += 7) {
      const Vector3d p = T * K.BackProject(u, v, r.depth_true_m.at<float>(v, u));
      if (r.object_index.at<int>(v, u) < 0) {
        EXPECT_NEAR(p.z(), 0.0, 2e-7);
      } else {
        EXPECT_TRUE(s.objects[0].primitives[0].Contains(p, 2e-6));
        EXPECT_FALSE(s.objects[0].primitives[0].Contains(p, -1e-4));  // on the surface, not inside
      }
      ++checked;
    }
  EXPECT_GT(checked, 6000);
  // The box's 15 mm top face spans 615 * 0.015 / 0.47 = 19.6 px across its width.
  const double px_per_m = K.fx / 0.47;
  EXPECT_NEAR(0.015 * px_per_m, 19.6, 0.1);
}

TEST(Synth, SensorNoiseAndHolesLikeAStereoCamera) {
  sim::SynthOptions opt;
  const sim::SynthScene s = sim::GenerateScene("pcd5000", 11, 100, opt);
  const sim::RenderedScene r = sim::RenderScene(s, opt);
  int holes = 0, valid = 0;
  std::vector<float> err;
  for (int v = 0; v < r.depth_m.rows; ++v)
    for (int u = 0; u < r.depth_m.cols; ++u) {
      const float d = r.depth_m.at<float>(v, u);
      if (d == 0) {
        ++holes;
      } else {
        ++valid;
        err.push_back(std::fabs(d - r.depth_true_m.at<float>(v, u)));
      }
    }
  const double hole_fraction = static_cast<double>(holes) / (holes + valid);
  EXPECT_GT(hole_fraction, 0.002);
  EXPECT_LT(hole_fraction, 0.10);
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  // sigma = 0.4 mm + 2.5 mm/m^2 z^2 is about 1 mm at 0.5 m; the median absolute error is 0.67 sigma.
  EXPECT_GT(err[err.size() / 2], 0.0004);
  EXPECT_LT(err[err.size() / 2], 0.0012);
}

TEST(Synth, LabelsSitOnGraspableObjects) {
  sim::SynthOptions opt;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const sim::SynthScene s = sim::GenerateScene("pcd5000", seed, 100, opt);
    const sim::RenderedScene r = sim::RenderScene(s, opt);
    std::mt19937_64 rng(seed);
    const auto pos = sim::PositiveRects(s, opt, &rng);
    ASSERT_FALSE(pos.empty());
    for (const auto& g : pos) {
      const int u = static_cast<int>(std::lround(g.rect.x)), v = static_cast<int>(std::lround(g.rect.y));
      ASSERT_TRUE(u >= 0 && v >= 0 && u < 640 && v < 480);
      const int obj = r.object_index.at<int>(v, u);
      ASSERT_GE(obj, 0) << "seed " << seed << ": positive centre off every object";
      EXPECT_TRUE(s.objects[obj].graspable());
      // The opening in pixels matches the labelled opening at the object's distance (within the tilt's effect).
      const double z = r.depth_true_m.at<float>(v, u);
      bool matches = false;
      for (const auto& f : s.objects[obj].families) {
        const double expect_px = f.opening_m * s.intrinsics.fx / z;
        matches |= g.rect.w > 0.85 * expect_px && g.rect.w < 1.15 * expect_px;
      }
      EXPECT_TRUE(matches) << "seed " << seed << ": opening " << g.rect.w << " px fits no family";
    }
  }
}

TEST(Synth, DatasetOnDiskIsCornellLayoutAndRepeatable) {
  TempDir a, b;
  const sim::SynthSummary sa = sim::WriteSynthDataset(a.path(), 3, 42, sim::SynthOptions{});
  sim::WriteSynthDataset(b.path(), 2, 42, sim::SynthOptions{});
  EXPECT_EQ(sa.scenes, 3);
  // Scene i does not depend on how many scenes were asked for.
  EXPECT_EQ(ReadTextFile(a / "pcd5001r.png"), ReadTextFile(b / "pcd5001r.png"));
  EXPECT_EQ(ReadTextFile(a / "pcd5001d.tiff"), ReadTextFile(b / "pcd5001d.tiff"));
  const Dataset ds = LoadCornell(a.path());
  EXPECT_EQ(ds.samples.size(), 3u);
  EXPECT_EQ(ds.depth_kind, DepthKind::kZ);
  EXPECT_EQ(ds.rects_skipped, 0);
  EXPECT_TRUE(ds.warnings.empty());
  EXPECT_EQ(ds.samples[0].id, "pcd5000");
  for (const Sample& s : ds.samples) EXPECT_GE(s.object_id, 100000);
  const auto j = nlohmann::json::parse(ReadTextFile(a / "scene.json"));
  ASSERT_EQ(j["scenes"].size(), 3u);
  EXPECT_EQ(j["depth_kind"], "z");
  const sim::SynthScene s0 = sim::SynthSceneFromJson(j["scenes"][0], "scene.json");
  EXPECT_EQ(ToJson(s0)["objects"], j["scenes"][0]["objects"]);
  EXPECT_EQ(LoadIntrinsics(a / "intrinsics.json").fx, Intrinsics::RealSenseD435().fx);
  EXPECT_THROW(sim::WriteSynthDataset(a.path(), 1, 0, sim::SynthOptions{}, 100),
               InputError);  // would collide with Cornell
}

TEST(Synth, AFixedCameraPoseIsUsedForEveryScene) {
  sim::SynthOptions opt;
  Eigen::Isometry3d T = test::CameraAboveTable(0.5, 3 * kPi / 180, Vector3d::UnitY(), 0.24, 0.0).table_from_camera;
  opt.table_from_camera = T;
  for (uint64_t seed : {1, 2, 3}) {
    const sim::SynthScene s = sim::GenerateScene("pcd5000", seed, 100, opt);
    EXPECT_TRUE(s.table_from_camera.isApprox(T, 1e-15));
    ASSERT_FALSE(s.objects.empty());
    // Objects around where the optical axis meets the table, all in view.
    const Vector3d o = T.translation(), d = T.linear().col(2);
    const Vector3d hit = o + (-o.z() / d.z()) * d;
    for (const auto& ob : s.objects) {
      const Vector3d c = ob.primitives[0].table_from_primitive.translation();
      EXPECT_LT((c - hit).head<2>().norm(), 0.15);
      const Eigen::Vector2d uv = opt.intrinsics.Project(T.inverse() * c);
      EXPECT_GT(uv.x(), 0);
      EXPECT_LT(uv.x(), opt.intrinsics.width);
    }
  }
  // A camera under the table or looking sideways is refused.
  T.translation().z() = -0.1;
  opt.table_from_camera = T;
  EXPECT_THROW(opt.Check(), InputError);
}

}  // namespace
}  // namespace grasp
