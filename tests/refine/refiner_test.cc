#include <grasp/refine/refiner.h>

#include <cmath>
#include <iostream>
#include <random>

#include <ceres/gradient_checker.h>
#include <opencv2/imgproc.hpp>
#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/sim/synth.h>
#include <grasp/refine/residuals.h>
#include "tests/synth_fixtures.h"

namespace grasp::refine {
namespace {

using Eigen::Vector3d;

struct Rendered {
  sim::SynthScene scene;
  sim::RenderedScene r;
};

Rendered Render(sim::SynthScene s, uint64_t seed) {
  s.seed = seed;
  Rendered out{s, sim::RenderScene(s, sim::SynthOptions{})};
  return out;
}

// The image rectangle of a grasp on the scene (table frame of the scene), perturbed in pixels and degrees.
GraspRect Perturbed(const sim::SynthScene& s, const Vector3d& center_t, const Vector3d& axis_t, double opening_m,
                    std::mt19937_64& rng, double sc_px = 6, double sa_deg = 12, double sw = 0.2) {
  GraspRect r = sim::ProjectGrasp(s, center_t, axis_t, opening_m, 0.015);
  std::normal_distribution<double> n(0, 1);
  r.x += sc_px * n(rng);
  r.y += sc_px * n(rng);
  r.theta = WrapAngle(r.theta + sa_deg * kPi / 180 * n(rng));
  r.w *= std::max(0.3, 1 + sw * n(rng));
  return r;
}

TEST(Refiner, PerturbedBoxGraspConvergesToItsAntipodalFamily) {
  RefineOptions opt;
  std::mt19937_64 rng(21);
  int tested = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const double yaw = 0.3 + 0.9 * trial;
    sim::SynthScene s = test::CameraAboveTable(0.5, 0.12, Vector3d(1, 0.3, 0));
    s.objects.push_back(test::BoxOnTable(0.07, 0.016, 0.03, yaw, 0.01, 0.02));
    const Rendered R = Render(s, 40 + trial);
    const PreparedScene ps = PrepareScene(R.r.depth_m, DepthKind::kZ, s.intrinsics, opt);
    const Eigen::Matrix3d Rb = s.objects[0].primitives[0].table_from_primitive.linear();
    const Vector3d across = Rb.col(1), along = Rb.col(0);
    const Vector3d centre = s.objects[0].primitives[0].table_from_primitive.translation() + Vector3d(0, 0, 0.015);
    const Vector3d start = centre + along * 0.01 * (trial % 3 - 1);
    const GraspRect in = Perturbed(s, start, across, 0.028, rng);
    const RefinedGrasp g = Refine(ps, in, opt);
    ASSERT_TRUE(g.report.feasible) << g.report.infeasible_reason;
    EXPECT_TRUE(g.quality.force_closure) << "trial " << trial;
    // Closing axis against the face normal, in the scene's table frame.
    const Eigen::Isometry3d& T = s.table_from_camera;
    const Vector3d axis_t = T.linear() * g.grasp3d.closing_axis;
    const double angle = std::acos(std::min(1.0, std::fabs(axis_t.normalized().dot(across)))) * 180 / kPi;
    EXPECT_LT(angle, 1.0) << "trial " << trial;
    // Centre on the mid-plane between the faces, in pixels at the object's distance.
    const Vector3d c_t = T * g.grasp3d.center_m;
    const double off_m = std::fabs((c_t - centre).dot(across));
    const double px = off_m * s.intrinsics.fx / g.grasp3d.center_m.z();
    EXPECT_LT(px, 1.0) << "trial " << trial;
    EXPECT_NEAR(g.grasp3d.opening_mm, 16.0, 1.0) << "trial " << trial;
    ++tested;
  }
  EXPECT_EQ(tested, 6);
}

// Along a box's long side every position is an equally good grasp to the edge and antipodal residuals; the refiner
// then takes the middle of the stretch where it stays in force closure, so grasps started anywhere along the side
// end at one place (the box's middle), not wherever they started.
TEST(Refiner, GraspsAlongALongFaceEndInItsMiddle) {
  std::mt19937_64 rng(8);
  sim::SynthScene s = test::CameraAboveTable(0.5, 0.1, Vector3d(1, 0.2, 0));
  s.objects.push_back(test::BoxOnTable(0.09, 0.018, 0.03, 0.5, 0.0, 0.01));
  const Rendered R = Render(s, 12);
  const Eigen::Matrix3d Rb = s.objects[0].primitives[0].table_from_primitive.linear();
  const Vector3d across = Rb.col(1), along = Rb.col(0);
  const Vector3d centre = s.objects[0].primitives[0].table_from_primitive.translation() + Vector3d(0, 0, 0.015);
  // The grasp set (its centring term) and, without it, the centring after the local solve both end in the
  // middle; with neither each grasp stays where it started. The set's climb reaches 5 sigma (about 24 mm here) from
  // where a grasp starts, so its starts are within 20 mm of the middle.
  for (const auto& [set, centring] : {std::pair{true, true}, std::pair{false, true}, std::pair{false, false}}) {
    RefineOptions opt;
    opt.grasp_set = set;
    opt.centre_along_face = centring;
    const PreparedScene ps = PrepareScene(R.r.depth_m, DepthKind::kZ, s.intrinsics, opt);
    std::vector<double> offsets;
    const double end = set ? 0.02 : 0.025;
    for (double start : {-end, -0.01, 0.0, 0.012, end}) {
      const GraspRect in = Perturbed(s, centre + along * start, across, 0.02, rng, 2, 4, 0.1);
      const RefinedGrasp g = Refine(ps, in, opt);
      ASSERT_TRUE(g.quality.force_closure) << "start " << start;
      EXPECT_EQ(g.report.grasp_set, set);
      if (!centring) {
        EXPECT_FALSE(g.report.centred_along_face);
      } else if (std::fabs(start) > 0.02 && !set) {  // (the set's grasps come centred: no second centring)
        EXPECT_TRUE(g.report.centred_along_face) << "start " << start;
      }
      offsets.push_back((s.table_from_camera * g.grasp3d.center_m - centre).dot(along));
    }
    const auto [lo, hi] = std::minmax_element(offsets.begin(), offsets.end());
    if (centring) {
      EXPECT_LT(*hi - *lo, 0.002) << "the grasps should meet in one place";
      for (double o : offsets) EXPECT_LT(std::fabs(o), 0.002) << "the box's middle";
    } else {
      EXPECT_GT(*hi - *lo, 0.03) << "without centring each grasp stays where it started";
    }
  }
}

// Restarts change nothing where the first local solve ends in force closure, and where it does not they either
// find a grasp in force closure or leave the result as it was; of poorly started candidates some are rescued.
TEST(Refiner, RestartsOnlyReplaceAFailedSolveByOneInForceClosure) {
  std::mt19937_64 rng(5);
  sim::SynthScene s = test::CameraAboveTable(0.5, 0.1, Vector3d(1, 0.2, 0));
  s.objects.push_back(test::BoxOnTable(0.06, 0.016, 0.03, 0.4, -0.03, 0.0));
  s.objects.push_back(test::BoxOnTable(0.05, 0.018, 0.04, 1.6, 0.05, 0.03, 2));
  const Rendered R = Render(s, 3);
  RefineOptions one, three;  // without the grasp set, which leaves nothing to restart on this scene
  one.restarts = 0;
  three.restarts = 3;
  one.grasp_set = three.grasp_set = false;
  const PreparedScene ps = PrepareScene(R.r.depth_m, DepthKind::kZ, s.intrinsics, one);
  int first_held = 0, rescued = 0, failed = 0;
  for (int k = 0; k < 24; ++k) {
    const auto& prim = s.objects[k % 2].primitives[0].table_from_primitive;
    const GraspRect in =
        Perturbed(s, prim.translation() + Vector3d(0, 0, 0.015), prim.linear().col(1), 0.025, rng, 12, 35, 0.3);
    const RefinedGrasp a = Refine(ps, in, one), b = Refine(ps, in, three);
    EXPECT_EQ(a.report.restarts, 0);
    EXPECT_LE(b.report.restarts, 3);
    if (b.report.restarts == 0 || !b.quality.force_closure) {  // no restart, or none that held: as without them
      EXPECT_EQ(b.rect.x, a.rect.x) << k;
      EXPECT_EQ(b.rect.y, a.rect.y) << k;
      EXPECT_EQ(b.rect.theta, a.rect.theta) << k;
      EXPECT_EQ(b.quality.force_closure, a.quality.force_closure) << k;
    }
    if (a.quality.force_closure && a.report.refined) {  // the first solve held: no restart
      ++first_held;
      EXPECT_EQ(b.report.restarts, 0) << k;
    } else if (b.quality.force_closure && b.report.refined) {
      ++rescued;
      EXPECT_GE(b.report.restarts, 1) << k;
    } else {
      ++failed;
    }
  }
  std::cout << first_held << " held at once, " << rescued << " rescued by a restart, " << failed << " failed\n";
  EXPECT_GT(first_held, 0);
  EXPECT_GT(rescued, 0);
  RefineOptions bad;
  bad.restarts = -1;
  EXPECT_THROW(bad.Check(), InputError);
}

TEST(Refiner, CylinderOpeningEqualsDiameter) {
  RefineOptions opt;
  std::mt19937_64 rng(5);
  for (double diameter : {0.012, 0.018}) {
    sim::SynthScene s = test::CameraAboveTable(0.5, 0.05);
    s.objects.push_back(test::UprightCylinderOnTable(diameter / 2, 0.05, -0.02, 0.01));
    const Rendered R = Render(s, 7);
    const PreparedScene ps = PrepareScene(R.r.depth_m, DepthKind::kZ, s.intrinsics, opt);
    for (int k = 0; k < 3; ++k) {
      const double a = 0.4 + k;
      const GraspRect in = Perturbed(s, Vector3d(-0.02, 0.01, 0.05), Vector3d(std::cos(a), std::sin(a), 0), 0.026, rng);
      const RefinedGrasp g = Refine(ps, in, opt);
      ASSERT_TRUE(g.report.feasible) << g.report.infeasible_reason;
      EXPECT_NEAR(g.grasp3d.opening_mm, diameter * 1000, 1.0) << "diameter " << diameter << " start " << k;
      EXPECT_TRUE(g.quality.force_closure);
    }
  }
}

TEST(Refiner, ObjectWiderThanTheGripperIsInfeasible) {
  RefineOptions opt;
  sim::SynthScene s = test::CameraAboveTable(0.5, 0.0);
  s.objects.push_back(test::BoxOnTable(0.08, 0.045, 0.03, 0.2));
  const Rendered R = Render(s, 3);
  const PreparedScene ps = PrepareScene(R.r.depth_m, DepthKind::kZ, s.intrinsics, opt);
  const Eigen::Matrix3d Rb = s.objects[0].primitives[0].table_from_primitive.linear();
  const GraspRect in = sim::ProjectGrasp(s, Vector3d(0, 0, 0.03), Rb.col(1), 0.05, 0.015);
  const RefinedGrasp g = Refine(ps, in, opt);
  EXPECT_FALSE(g.report.feasible);
  EXPECT_FALSE(g.quality.force_closure);
  EXPECT_NE(g.report.infeasible_reason.find("wide"), std::string::npos) << g.report.infeasible_reason;
}

// ObjectExtent skips the samples whose sign cannot change; it must find what marching every cell finds.
std::optional<std::pair<double, double>> ExtentCellByCell(const HeightMap& map, double X, double Y, double phi,
                                                          double reach) {
  const double ux = std::cos(phi), uy = std::sin(phi), step = map.res;
  const auto f = [&](double t) { return map.Sdf(X + t * ux, Y + t * uy); };
  const auto cross = [&](double t_in, double t_out) {
    const double a = f(t_in), b = f(t_out);
    return a == b ? t_in : t_in + (t_out - t_in) * a / (a - b);
  };
  if (f(0) < 0) {
    double tp = 0, tm = 0;
    while (tp < reach && f(tp + step) < 0) tp += step;
    while (tm > -reach && f(tm - step) < 0) tm -= step;
    if (tp >= reach || tm <= -reach) return std::pair<double, double>{tm, tp};
    return std::pair<double, double>{cross(tm, tm - step), cross(tp, tp + step)};
  }
  double tp = reach, tm = -reach;
  while (tp > 0 && f(tp) >= 0) tp -= step;
  while (tm < 0 && f(tm) >= 0) tm += step;
  if (tp <= 0 || tm >= 0) return std::nullopt;
  return std::pair<double, double>{cross(tm, tm - step), cross(tp, tp + step)};
}

TEST(Refiner, ObjectExtentFindsWhatACellByCellMarchFinds) {
  RefineOptions opt;
  sim::SynthScene s = test::CameraAboveTable(0.5, 0.1);
  s.objects.push_back(test::BoxOnTable(0.07, 0.02, 0.03, 0.6, 0.0, 0.0));
  s.objects.push_back(test::UprightCylinderOnTable(0.008, 0.05, 0.05, 0.03));
  const Rendered R = Render(s, 11);
  const PreparedScene ps = PrepareScene(R.r.depth_m, DepthKind::kZ, s.intrinsics, opt);
  const HeightMap& m = *ps.map;
  // Lines through points around the objects (the table frame's origin is the camera's foot, not the scene's).
  const Vector3d box_t = m.CameraToTable(s.table_from_camera.inverse() * Vector3d(0, 0, 0.03));
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> off(-0.04, 0.04), ang(0, kPi), reach(0.02, 0.08);
  int hits = 0, inside = 0;
  for (int k = 0; k < 1000; ++k) {
    const double X = box_t.x() + off(rng), Y = box_t.y() + off(rng), phi = ang(rng), r = reach(rng);
    const auto a = ObjectExtent(m, X, Y, phi, r), b = ExtentCellByCell(m, X, Y, phi, r);
    ASSERT_EQ(a.has_value(), b.has_value()) << k;
    if (!a) continue;
    ++hits;
    inside += m.Sdf(X, Y) < 0;
    EXPECT_NEAR(a->first, b->first, 1e-12) << k;
    EXPECT_NEAR(a->second, b->second, 1e-12) << k;
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(inside, 5);
}

TEST(Refiner, HolesInTheDepthNeitherCrashNorBias) {
  RefineOptions opt;
  sim::SynthScene s = test::CameraAboveTable(0.5, 0.1);
  s.objects.push_back(test::BoxOnTable(0.07, 0.016, 0.03, 0.8, 0.0, 0.0));
  const Rendered R = Render(s, 11);
  cv::Mat holey = R.r.depth_m.clone();
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  for (int v = 0; v < holey.rows; ++v)
    for (int c = 0; c < holey.cols; ++c)
      if (u(rng) < 0.15) holey.at<float>(v, c) = 0;     // 15 % random dropouts
  cv::circle(holey, {330, 250}, 6, cv::Scalar(0), -1);  // and a hole on the object
  holey.at<float>(0, 0) = std::nanf("");
  const Eigen::Matrix3d Rb = s.objects[0].primitives[0].table_from_primitive.linear();
  const GraspRect in = sim::ProjectGrasp(s, Vector3d(0.004, 0.003, 0.03), Rb.col(1), 0.026, 0.015);
  const RefinedGrasp clean = Refine(PrepareScene(R.r.depth_m, DepthKind::kZ, s.intrinsics, opt), in, opt);
  const RefinedGrasp holes = Refine(PrepareScene(holey, DepthKind::kZ, s.intrinsics, opt), in, opt);
  ASSERT_TRUE(holes.report.feasible);
  ASSERT_TRUE(clean.report.feasible);
  EXPECT_TRUE(holes.quality.force_closure);
  EXPECT_NEAR(holes.grasp3d.opening_mm, clean.grasp3d.opening_mm, 0.5);
  EXPECT_NEAR(holes.grasp3d.opening_mm, 16.0, 1.0);
  // Same grasp family: on the box's mid-plane (sliding along the box is the same grasp), the same closing axis.
  const Eigen::Isometry3d& T = s.table_from_camera;
  const Vector3d across = Rb.col(1), centre = s.objects[0].primitives[0].table_from_primitive.translation();
  for (const RefinedGrasp* g : {&clean, &holes}) {
    const double off_px =
        std::fabs((T * g->grasp3d.center_m - centre).dot(across)) * s.intrinsics.fx / g->grasp3d.center_m.z();
    EXPECT_LT(off_px, 1.0);
    EXPECT_LT(std::acos(std::min(1.0, std::fabs((T.linear() * g->grasp3d.closing_axis).dot(across)))) * 180 / kPi, 1.0);
  }
  // All holes: a clear error, not a number.
  EXPECT_THROW(PrepareScene(cv::Mat::zeros(480, 640, CV_32F), DepthKind::kZ, s.intrinsics, opt), InputError);
}

// The autodiff residuals against central differences with small absolute steps. (ceres::GradientChecker's Ridders
// extrapolation assumes a smooth function; bicubic interpolation is only C1, so its second derivative jumps at
// every cell boundary and Ridders' estimates disagree by up to 10 % there. Central differences over 10 nm do not
// straddle a cell boundary.)
TEST(Residuals, AutodiffMatchesCentralDifferences) {
  RefineOptions opt;
  sim::SynthScene s = test::CameraAboveTable(0.5, 0.1);
  s.objects.push_back(test::BoxOnTable(0.07, 0.016, 0.03, 0.8));
  const Rendered R = Render(s, 1);
  const PreparedScene ps = PrepareScene(R.r.depth_m, DepthKind::kZ, s.intrinsics, opt);
  const HeightMap* m = ps.map.get();
  std::vector<std::unique_ptr<ceres::CostFunction>> fns;
  fns.emplace_back(JawEdgeResidual::Create(m, 1, 0.015, 11, 0.0005, 3));
  fns.emplace_back(JawEdgeResidual::Create(m, -1, 0.015, 11, 0.0005, 3));
  fns.emplace_back(AntipodalResidual::Create(m, 1, 0.5, 0.02, 0.02, 0.045, 19));
  fns.emplace_back(AntipodalResidual::Create(m, -1, 0.5, 0.02, 0.02, 0.045, 19));
  fns.emplace_back(ClearanceResidual::Create(m, 1, opt.gripper, 0.001, 0.001));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto lifted =
      LiftRect(ps, sim::ProjectGrasp(s, Vector3d(0, 0, 0.03), Vector3d(-std::sin(0.8), std::cos(0.8), 0), 0.02, 0.015));
  ASSERT_TRUE(lifted.has_value());
  int checked = 0;
  for (int trial = 0; trial < 10; ++trial) {
    double x[4] = {(*lifted)[0] + 0.002 * u(rng), (*lifted)[1] + 0.002 * u(rng), (*lifted)[2] + 0.2 * u(rng),
                   0.0085 + 0.002 * u(rng)};
    for (const auto& f : fns) {
      const int n = f->num_residuals();
      std::vector<double> r(n), rp(n), rm(n), J(4 * n);
      double* jac[] = {J.data()};
      const double* p[] = {x};
      ASSERT_TRUE(f->Evaluate(p, r.data(), jac));
      for (int j = 0; j < 4; ++j) {
        const double h = j == 2 ? 1e-7 : 1e-8;
        double xp[4] = {x[0], x[1], x[2], x[3]}, xm[4] = {x[0], x[1], x[2], x[3]};
        xp[j] += h;
        xm[j] -= h;
        const double* pp[] = {xp};
        const double* pm[] = {xm};
        f->Evaluate(pp, rp.data(), nullptr);
        f->Evaluate(pm, rm.data(), nullptr);
        for (int i = 0; i < n; ++i) {
          const double num = (rp[i] - rm[i]) / (2 * h), ad = J[i * 4 + j];
          EXPECT_NEAR(ad, num, 1e-4 * std::max(1.0, std::fabs(num)) + 1e-3) << "residual row " << i << " param " << j;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 500);
}

// The prior is the residual with a hand-written Jacobian: ceres::GradientChecker must accept it.
TEST(Residuals, GradientCheckerPassesForTheHandWrittenPrior) {
  const double x0[4] = {0.01, -0.02, 0.3, 0.009};
  PriorResidual prior(x0, 0.003, 0.2, 0.003);
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-4;  // stay clear of the wrap's jumps at +-pi/2
  ceres::GradientChecker checker(&prior, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  for (double dphi : {0.1, 1.2, -1.4, 3.0}) {  // also across the pi wrap's far side
    double x[4] = {0.012, -0.018, 0.3 + dphi, 0.0075};
    const double* params[] = {x};
    ceres::GradientChecker::ProbeResults res;
    EXPECT_TRUE(checker.Probe(params, 1e-6, &res)) << res.error_log;
    double r[4];
    prior.Evaluate(params, r, nullptr);
    EXPECT_LE(std::fabs(r[2] * 0.2), kPi / 2 + 1e-12);  // wrapped: a grasp turned by pi is the same grasp
  }
}

}  // namespace
}  // namespace grasp::refine
