#include <grasp/refine/grasp_set.h>

#include <cmath>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/refine/refiner.h>
#include <grasp/sim/synth.h>
#include "tests/synth_fixtures.h"

namespace grasp::refine {
namespace {

using Eigen::Vector3d;

struct Scene {
  sim::SynthScene synth;
  sim::RenderedScene rendered;
};

// Two boxes on a table seen from 0.5 m, tilted: one narrow enough for the default gripper across its width.
Scene TwoBoxes() {
  Scene s{test::CameraAboveTable(0.5, 0.12, Vector3d(1, 0.3, 0)), {}};
  s.synth.objects.push_back(test::BoxOnTable(0.07, 0.016, 0.03, 0.7, 0.0, 0.02));
  s.synth.objects.push_back(test::BoxOnTable(0.05, 0.018, 0.04, 1.9, 0.07, -0.03, 2));
  s.synth.seed = 4;
  s.rendered = sim::RenderScene(s.synth, sim::SynthOptions{});
  return s;
}

GraspRect Perturb(GraspRect r, std::mt19937_64& rng, double sc_px, double sa_deg) {
  std::normal_distribution<double> n(0, 1);
  r.x += sc_px * n(rng);
  r.y += sc_px * n(rng);
  r.theta = WrapAngle(r.theta + sa_deg * kDeg * n(rng));
  return r;
}

GraspRect TrueAcross(const sim::SynthScene& s, int object, double along_m) {
  const Eigen::Isometry3d& T = s.objects[object].primitives[0].table_from_primitive;
  const Vector3d centre = T.translation() + Vector3d(0, 0, 0.015) + T.linear().col(0) * along_m;
  return sim::ProjectGrasp(s, centre, T.linear().col(1), 0.025, 0.015);
}

// The promise: the answer does not depend on where in the neighbourhood the candidate starts. Thirty starts
// scattered as a detector errs (6 px, 12 degrees) about a refined grasp all come back to the same grasp, exactly;
// without the set (the ablation) the answers move with the start (on this clean scene by a fraction of a pixel; on
// real frames by several: grasp bench real).
TEST(GraspSet, SameAnswerFromManyStartsInOneNeighbourhood) {
  const Scene s = TwoBoxes();
  for (bool set : {true, false}) {
    RefineOptions opt;
    opt.grasp_set = set;
    const PreparedScene ps = PrepareScene(s.rendered.depth_m, DepthKind::kZ, s.synth.intrinsics, opt);
    const RefinedGrasp first = Refine(ps, TrueAcross(s.synth, 0, 0.01), opt);
    ASSERT_TRUE(first.quality.force_closure);
    EXPECT_EQ(first.report.grasp_set, set);
    std::mt19937_64 rng(3);
    double spread = 0;
    int same = 0;
    for (int k = 0; k < 30; ++k) {
      const RefinedGrasp g = Refine(ps, Perturb(first.rect, rng, 6, 12), opt);
      const double d = std::hypot(g.rect.x - first.rect.x, g.rect.y - first.rect.y);
      spread = std::max(spread, d);
      same +=
          d < 1e-9 && std::fabs(g.rect.theta - first.rect.theta) < 1e-12 && std::fabs(g.rect.w - first.rect.w) < 1e-9;
      if (set) {
        EXPECT_TRUE(g.quality.force_closure) << k;
      }
    }
    if (set) {
      EXPECT_EQ(same, 30) << "largest distance " << spread << " px";
    } else {
      EXPECT_GT(spread, 1e-3) << "without the set the answers should move with the start (the test's power)";
    }
  }
}

// Every grasp in the set is feasible for the gripper; those in force closure are measured so; the objects are the two
// boxes (each its own component), and a candidate on one box goes to a grasp on that box.
TEST(GraspSet, ObjectsAndTheirGraspsAreTheScenes) {
  const Scene s = TwoBoxes();
  RefineOptions opt;
  const PreparedScene ps = PrepareScene(s.rendered.depth_m, DepthKind::kZ, s.synth.intrinsics, opt);
  const std::vector<GraspSetObject> objects = ps.grasp_set->Objects(ps, opt);
  int large = 0;
  for (const GraspSetObject& o : objects) large += o.area_m2 > 5e-4;
  EXPECT_EQ(large, 2);
  for (const GraspSetObject& o : objects) {
    if (o.area_m2 < 5e-4) continue;
    const std::vector<GraspSetMember> members = ps.grasp_set->Members(ps, opt, o.label);
    int fc = 0;
    for (const GraspSetMember& m : members) {
      EXPECT_LE(2 * m.x[3], opt.gripper.max_opening_m);
      fc += m.quality.force_closure;
      const GraspQuality q = EvaluateGrasp(ps, m.x, opt);
      EXPECT_EQ(q.force_closure, m.quality.force_closure);
    }
    EXPECT_GT(fc, 20) << "object " << o.label;
  }
  for (int object : {0, 1}) {
    const RefinedGrasp g = Refine(ps, TrueAcross(s.synth, object, 0.0), opt);
    ASSERT_TRUE(g.report.grasp_set);
    const Vector3d c = s.synth.table_from_camera * g.grasp3d.center_m;
    const Vector3d o = s.synth.objects[object].primitives[0].table_from_primitive.translation();
    EXPECT_LT((c - o).head<2>().norm(), 0.03) << "object " << object;
  }
  EXPECT_THROW(ps.grasp_set->Members(ps, opt, 0), InputError);
}

// The set is built once per frame and shared: candidates refined from two threads at once give what one thread
// gives.
TEST(GraspSet, SharedAcrossThreads) {
  const Scene s = TwoBoxes();
  RefineOptions opt;
  const PreparedScene ps = PrepareScene(s.rendered.depth_m, DepthKind::kZ, s.synth.intrinsics, opt);
  std::vector<GraspRect> starts;
  std::mt19937_64 rng(11);
  for (int k = 0; k < 8; ++k) starts.push_back(Perturb(TrueAcross(s.synth, k % 2, 0.0), rng, 6, 12));
  std::vector<RefinedGrasp> a(starts.size()), b(starts.size());
  std::thread t1([&] {
    for (size_t k = 0; k < starts.size(); k += 2) a[k] = Refine(ps, starts[k], opt);
  });
  std::thread t2([&] {
    for (size_t k = 1; k < starts.size(); k += 2) a[k] = Refine(ps, starts[k], opt);
  });
  t1.join();
  t2.join();
  const PreparedScene fresh = PrepareScene(s.rendered.depth_m, DepthKind::kZ, s.synth.intrinsics, opt);
  for (size_t k = 0; k < starts.size(); ++k) {
    b[k] = Refine(fresh, starts[k], opt);
    EXPECT_EQ(a[k].rect.x, b[k].rect.x) << k;
    EXPECT_EQ(a[k].rect.theta, b[k].rect.theta) << k;
  }
}

// Two cans standing side by side, touching: one component of the height map, two objects of the set (parted at
// the neck between them); without the split, one.
TEST(GraspSet, TouchingObjectsArePartedAtTheirNeck) {
  sim::SynthScene s = test::CameraAboveTable(0.5, 0.1, Vector3d(1, 0.3, 0));
  s.objects.push_back(test::UprightCylinderOnTable(0.03, 0.1, -0.03, 0.0, 1));
  s.objects.push_back(test::UprightCylinderOnTable(0.03, 0.1, 0.0301, 0.0, 2));
  s.seed = 6;
  const sim::RenderedScene r = sim::RenderScene(s, sim::SynthOptions{});
  const auto large = [&](bool split) {
    RefineOptions opt;
    if (!split) opt.set.split_depth_m = 0;
    const PreparedScene ps = PrepareScene(r.depth_m, DepthKind::kZ, s.intrinsics, opt);
    int n = 0;
    for (const GraspSetObject& o : ps.grasp_set->Objects(ps, opt)) {
      n += o.area_m2 > 1e-3;
    }
    return n;
  };
  EXPECT_EQ(large(false), 1);
  EXPECT_EQ(large(true), 2);
}

TEST(GraspSet, OptionsOutOfRangeAreNamed) {
  RefineOptions opt;
  opt.set.angle_step_deg = 0;
  try {
    opt.Check();
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("angle_step_deg"), std::string::npos) << e.what();
  }
  opt.set = {};
  opt.set.w_centring = -1;
  EXPECT_THROW(opt.Check(), InputError);
  opt.set = {};
  opt.set.max_climb = -1;
  EXPECT_THROW(opt.Check(), InputError);
  opt.grasp_set = false;  // the ablation does not read the set's options
  EXPECT_NO_THROW(opt.Check());
}

}  // namespace
}  // namespace grasp::refine
