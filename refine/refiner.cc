#include <grasp/refine/refiner.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <ceres/ceres.h>
#include <nlopt.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/refine/residuals.h>

namespace grasp::refine {

namespace {
constexpr double kSigmaEdgeM = 0.0005;   // edge residual scale
constexpr double kInsideWeight = 3.0;    // a jaw cutting into the object costs three times one resting outside
constexpr double kSigmaSin = 0.02;       // alignment scale (sin of the contact angle, about 1 degree)
constexpr double kSigmaCone = 0.02;      // outside the friction cone
constexpr double kSigmaClearM = 0.001;   // clearance scale
constexpr double kClearMarginM = 0.001;  // fingers close this far above what lies under their path
constexpr double kMinHalfOpeningM = 0.0005;
}  // namespace

void RefineOptions::Check() const {
  gripper.Check("refine gripper");
  if (!(friction_mu > 0)) throw InputError("refine: friction_mu must be positive");
  if (!(sigma_center_px > 0 && sigma_angle_deg > 0 && sigma_opening_frac > 0))
    throw InputError("refine: the input's sigmas must be positive");
  if (!(restarts >= 0 && restarts <= 100)) throw InputError("refine: restarts must be in [0, 100]");
  if (centre_along_face && !(face_reach_m >= 0 && face_reach_m <= 1))
    throw InputError("refine: face_reach_m must be in [0, 1] m");
  if (!(global_box_sigmas > 0) || global_evaluations < 0 || max_iterations < 1 || edge_samples < 1)
    throw InputError("refine: search box, evaluations, iterations and samples must be positive");
  if (gripper.max_opening_m <= 2 * gripper.clearance_m)
    throw InputError("refine gripper: max_opening_m must exceed twice clearance_m");
  height_map.Check();
}

PreparedScene PrepareScene(const cv::Mat& depth_m, DepthKind kind, const Intrinsics& K, const RefineOptions& opt,
                           bool approximate_intrinsics) {
  opt.Check();
  K.Check();
  if (depth_m.cols != K.width || depth_m.rows != K.height)
    throw InputError("depth image is " + std::to_string(depth_m.cols) + "x" + std::to_string(depth_m.rows) +
                     " but the intrinsics are for " + std::to_string(K.width) + "x" + std::to_string(K.height));
  PreparedScene s;
  s.intrinsics = K;
  s.depth_kind = kind;
  s.approximate = approximate_intrinsics;
  auto t0 = std::chrono::steady_clock::now();
  const auto lap = [&t0](double* ms) {
    const auto t = std::chrono::steady_clock::now();
    *ms = std::chrono::duration<double, std::milli>(t - t0).count();
    t0 = t;
  };
  const cv::Mat z = ToZDepth(depth_m, kind, K);
  lap(&s.timings.z_depth_ms);
  s.z_filled = FillHoles(z);
  lap(&s.timings.fill_ms);
  TablePlaneOptions table = opt.table;
  if (approximate_intrinsics) {  // a range image through nominal intrinsics: fit the flat middle, more loosely
    table.roi_fraction = std::min(table.roi_fraction, 0.5);
    table.inlier_tolerance_m = std::max(table.inlier_tolerance_m, 0.006);
  }
  s.table = FitTablePlane(z, K, table);
  lap(&s.timings.table_ms);
  s.map = BuildHeightMap(s.z_filled, K, s.table.plane, s.table.rms_m, opt.height_map);
  lap(&s.timings.height_map_ms);
  s.height_m = HeightAboveTable(s.z_filled, K, s.table.plane);
  lap(&s.timings.heights_ms);
  return s;
}

std::optional<std::array<double, 4>> LiftRect(const PreparedScene& scene, const GraspRect& rect) {
  const cv::Mat& z = scene.z_filled;
  const int u = static_cast<int>(std::lround(rect.x)), v = static_cast<int>(std::lround(rect.y));
  if (u < 0 || v < 0 || u >= z.cols || v >= z.rows) return std::nullopt;
  // The tallest surface inside the rectangle.
  const Vec2 a = rect.ClosingAxis() * (rect.w / 2), b = rect.PlateAxis() * (rect.h / 2);
  double top = 0;
  for (int i = -4; i <= 4; ++i)
    for (int j = -2; j <= 2; ++j) {
      const Vec2 q = rect.Center() + a * (i / 4.0) + b * (j / 2.0);
      const int qu = static_cast<int>(std::lround(q.x())), qv = static_cast<int>(std::lround(q.y()));
      if (qu < 0 || qv < 0 || qu >= z.cols || qv >= z.rows) continue;
      top = std::max(top, static_cast<double>(scene.height_m.at<float>(qv, qu)));
    }
  const HeightMap& m = *scene.map;
  const Eigen::Isometry3d table_from_camera = m.camera_from_table.inverse();
  const auto at_height = [&](double px, double py) -> std::optional<Eigen::Vector3d> {
    const Eigen::Vector3d o = table_from_camera.translation();
    const Eigen::Vector3d d = table_from_camera.linear() * scene.intrinsics.Ray(px, py);
    if (std::fabs(d.z()) < 1e-9) return std::nullopt;
    const double t = (top - o.z()) / d.z();
    if (!(t > 0)) return std::nullopt;
    return Eigen::Vector3d(o + t * d);
  };
  const auto c = at_height(rect.x, rect.y), e1 = at_height(rect.x + a.x(), rect.y + a.y()),
             e0 = at_height(rect.x - a.x(), rect.y - a.y());
  if (!c || !e1 || !e0) return std::nullopt;
  const Eigen::Vector3d axis = *e1 - *e0;
  return std::array<double, 4>{c->x(), c->y(), std::atan2(axis.y(), axis.x()), 0.5 * axis.head<2>().norm()};
}

std::optional<std::pair<double, double>> ObjectExtent(const HeightMap& map, double X, double Y, double phi,
                                                      double reach) {
  // The outline is the zero level of the signed distance field (the same the residuals see), sampled every cell
  // along the line, the crossing interpolated between the two samples around it. The march skips the samples that
  // cannot change sign: a distance field changes by at most its distance over that distance, so from a sample
  // with |sdf| = d the next floor(kSafe d / step) samples keep its sign (kSafe < 1 allows for the interpolant's
  // overshoot). That finds the same samples as stepping every cell, with a few lookups instead of a hundred.
  constexpr double kSafe = 0.7;
  const double ux = std::cos(phi), uy = std::sin(phi), step = map.res;
  const auto f = [&](double t) { return map.Sdf(X + t * ux, Y + t * uy); };
  const auto skip = [&](double value) { return std::max(1, static_cast<int>(kSafe * std::fabs(value) / step)); };
  const auto cross = [&](double t_in, double t_out) {  // linear interpolation of the zero between two samples
    const double a = f(t_in), b = f(t_out);
    return a == b ? t_in : t_in + (t_out - t_in) * a / (a - b);
  };
  if (f(0) < 0) {  // on the object: march out both ways to the last sample inside
    const auto out = [&](double dir) {
      double t = 0;
      while (std::fabs(t) < reach) {
        const double next = f(t + dir * step);
        if (next >= 0) break;
        for (int k = skip(next); k > 0 && std::fabs(t) < reach; --k) t += dir * step;
      }
      return t;
    };
    const double tp = out(1), tm = out(-1);
    if (tp >= reach || tm <= -reach) return std::pair<double, double>{tm, tp};  // reaches past the search
    return std::pair<double, double>{cross(tm, tm - step), cross(tp, tp + step)};
  }
  // Off the object: march in from the open jaws to the first sample inside.
  const auto in = [&](double dir) {
    double t = dir * reach;
    while (dir * t > 0) {
      const double v = f(t);
      if (v < 0) break;
      for (int k = skip(v); k > 0 && dir * t > 0; --k) t -= dir * step;
    }
    return t;
  };
  const double tp = in(1), tm = in(-1);
  if (tp <= 0 || tm >= 0) return std::nullopt;
  return std::pair<double, double>{cross(tm, tm - step), cross(tp, tp + step)};
}

namespace {

struct Costs {
  double edge = 0, antipodal = 0, clearance = 0, prior = 0;
  double Total() const { return edge + antipodal + clearance + prior; }
};

// The refiner's problem: residual functors, their robust losses and the same cost evaluated in plain doubles for
// the derivative-free global step.
class GraspProblem {
 public:
  GraspProblem(const HeightMap* map, const RefineOptions& opt, const double* prior_x, double sigma_c,
               double sigma_phi, double sigma_s)
      : edge_{JawEdgeResidual(map, 1, opt.gripper.plate_size_m, opt.edge_samples, kSigmaEdgeM, kInsideWeight),
              JawEdgeResidual(map, -1, opt.gripper.plate_size_m, opt.edge_samples, kSigmaEdgeM, kInsideWeight)},
        anti_{AntipodalResidual(map, 1, opt.friction_mu, kSigmaSin, kSigmaCone, opt.normal_window_m,
                                opt.normal_samples),
              AntipodalResidual(map, -1, opt.friction_mu, kSigmaSin, kSigmaCone, opt.normal_window_m,
                                opt.normal_samples)},
        clear_{ClearanceResidual(map, 1, opt.gripper, kClearMarginM, kSigmaClearM),
               ClearanceResidual(map, -1, opt.gripper, kClearMarginM, kSigmaClearM)},
        prior_(prior_x, sigma_c, sigma_phi, sigma_s),
        prior_x_{prior_x[0], prior_x[1], prior_x[2], prior_x[3]},
        prior_sigma_{sigma_c, sigma_phi, sigma_s},
        edge_loss_(1.0),
        anti_loss_(1.0) {}

  Costs Evaluate(const double* x) const {
    Costs c;
    double rho[3];
    for (int s = 0; s < 2; ++s) {
      double r[ClearanceResidual::kNum];
      edge_[s](x, r);
      edge_loss_.Evaluate(r[0] * r[0] + r[1] * r[1], rho);
      c.edge += 0.5 * rho[0];
      anti_[s](x, r);
      anti_loss_.Evaluate(r[0] * r[0] + r[1] * r[1], rho);
      c.antipodal += 0.5 * rho[0];
      clear_[s](x, r);
      for (int k = 0; k < ClearanceResidual::kNum; ++k) c.clearance += 0.5 * r[k] * r[k];
    }
    double r[4];
    const double* p[1] = {x};
    prior_.Evaluate(p, r, nullptr);
    for (double v : r) c.prior += 0.5 * v * v;
    return c;
  }

  // Builds the Ceres problem over x (owned by the caller).
  void AddTo(ceres::Problem* problem, double* x, const double* lo, const double* hi) const {
    for (int s = 0; s < 2; ++s) {
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<JawEdgeResidual, 2, 4>(new JawEdgeResidual(edge_[s])),
                                new ceres::HuberLoss(1.0), x);
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<AntipodalResidual, 2, 4>(new AntipodalResidual(anti_[s])),
          new ceres::CauchyLoss(1.0), x);
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<ClearanceResidual, ClearanceResidual::kNum, 4>(
                                    new ClearanceResidual(clear_[s])),
                                nullptr, x);
    }
    problem->AddResidualBlock(new PriorResidual(prior_x_, prior_sigma_[0], prior_sigma_[1], prior_sigma_[2]), nullptr, x);
    for (int i = 0; i < 4; ++i) {
      problem->SetParameterLowerBound(x, i, lo[i]);
      problem->SetParameterUpperBound(x, i, hi[i]);
    }
  }

 private:
  JawEdgeResidual edge_[2];
  AntipodalResidual anti_[2];
  ClearanceResidual clear_[2];
  PriorResidual prior_;
  double prior_x_[4], prior_sigma_[3];
  ceres::HuberLoss edge_loss_;
  ceres::CauchyLoss anti_loss_;
};

}  // namespace

GraspQuality EvaluateGrasp(const PreparedScene& scene, const double* x, const RefineOptions& opt) {
  const HeightMap& m = *scene.map;
  GraspQuality q;
  const double ux = std::cos(x[2]), uy = std::sin(x[2]);
  double worst_angle = 0, worst_edge = 0;
  bool faces_out = true;
  for (double side : {1.0, -1.0}) {
    const AntipodalResidual contact(&m, side, opt.friction_mu, kSigmaSin, kSigmaCone, opt.normal_window_m,
                                    opt.normal_samples);
    double sin_a, cos_a;
    contact.Angles(x, &sin_a, &cos_a);
    faces_out = faces_out && cos_a > 0;
    worst_angle = std::max(worst_angle, cos_a > 0 ? std::asin(std::min(1.0, std::fabs(sin_a))) : kPi / 2);
    const JawEdgeResidual edge(&m, side, opt.gripper.plate_size_m, opt.edge_samples, 1.0, 1.0);
    double r[2];
    edge(x, r);  // with unit scale and weight r[0] is the jaw's softmin distance itself
    worst_edge = std::max(worst_edge, std::fabs(r[0]));
  }
  // Smallest margin under the fingers' path (same samples as the clearance residual).
  const double top = m.Height(x[0], x[1]);
  const double zg = opt.gripper.GraspHeight(top);
  double margin = 1e9;
  for (double side : {1.0, -1.0}) {
    const double sx = side * ux, sy = side * uy, vx = -sy, vy = sx;
    const double outer = 0.5 * opt.gripper.max_opening_m + opt.gripper.finger_width_m;
    for (int j = 0; j < 12; ++j) {
      const double d = x[3] + 0.0008 + (outer - x[3] - 0.0008) * j / 11.0;
      for (int k = 0; k < 5; ++k) {
        const double t = opt.gripper.plate_size_m * (k / 4.0 - 0.5);
        margin = std::min(margin, zg - m.Height(x[0] + d * sx + t * vx, x[1] + d * sy + t * vy));
      }
    }
  }
  q.antipodal_angle_deg = worst_angle * 180 / kPi;
  q.edge_distance_mm = worst_edge * 1000;
  q.clearance_mm = margin * 1000;
  q.force_closure = faces_out && worst_angle < std::atan(opt.friction_mu) && margin >= 0 && worst_edge < 0.0015;
  return q;
}

namespace {

// The largest half contact separation the gripper takes with its clearance on both sides.
double MaxHalfOpening(const RefineOptions& opt) { return 0.5 * opt.gripper.max_opening_m - opt.gripper.clearance_m; }
// How far from the grasp centre the open fingers' outer faces reach.
double JawReach(const RefineOptions& opt) { return 0.5 * opt.gripper.max_opening_m + opt.gripper.finger_width_m; }
// Whether an object extent along the closing line fits between the open jaws with the clearance on both sides.
bool ExtentFits(const std::pair<double, double>& ext, const RefineOptions& opt) {
  return ext.second - ext.first + 2 * opt.gripper.clearance_m <= opt.gripper.max_opening_m;
}

// Closes the jaws along x's line: the half opening becomes the object's extent there and the centre its middle
// (the contacts' midpoint), when the line meets an object; the half opening is kept within the gripper's range.
void CloseOntoObject(const HeightMap& map, const RefineOptions& opt, double* x) {
  const double s_max = MaxHalfOpening(opt);
  const double reach = JawReach(opt);
  if (const auto ext = ObjectExtent(map, x[0], x[1], x[2], std::max(reach, 2 * x[3]))) {
    const double mid = 0.5 * (ext->second + ext->first);
    x[0] += mid * std::cos(x[2]);
    x[1] += mid * std::sin(x[2]);
    x[3] = 0.5 * (ext->second - ext->first);
  }
  x[3] = std::clamp(x[3], kMinHalfOpeningM, s_max);
}

// Everything that follows from a table-frame grasp x: feasibility, quality, the 3-D grasp and the rectangle.
void Describe(const PreparedScene& scene, const RefineOptions& opt, const double* x, RefinedGrasp* out) {
  std::copy(x, x + 4, out->table_params);
  const HeightMap& map = *scene.map;
  out->report.feasible = false;
  out->report.infeasible_reason.clear();

  const double ux = std::cos(x[2]), uy = std::sin(x[2]);
  const double top = map.Height(x[0], x[1]);
  const double zg = opt.gripper.GraspHeight(top);
  const Eigen::Vector3d c_t(x[0], x[1], zg);
  const Eigen::Vector3d u_t(ux, uy, 0);
  // The contacts are where each plate touches (t* along it), not necessarily in the plates' middles: on a cylinder
  // met off its axis the touching points are both off by the same amount, and their midpoint is the axis.
  const Eigen::Vector3d v_t(-uy, ux, 0);
  const double t1 = JawEdgeResidual(&map, 1, opt.gripper.plate_size_m, opt.edge_samples, 1, 1).ContactOffset(x);
  const double t2 = JawEdgeResidual(&map, -1, opt.gripper.plate_size_m, opt.edge_samples, 1, 1).ContactOffset(x);
  const Eigen::Vector3d p1 = c_t + x[3] * u_t + t1 * v_t, p2 = c_t - x[3] * u_t + t2 * v_t;
  // Feasibility: the object's extent along the final closing line must fit between the open jaws.
  const Eigen::Vector3d mid_line = 0.5 * (p1 + p2);  // the contacts' line, which the jaws close along
  const auto ext = ObjectExtent(map, mid_line.x(), mid_line.y(), x[2], 0.2);
  char buf[200];
  if (!ext) {
    out->report.infeasible_reason = "no object between the jaws";
  } else {
    const double width = ext->second - ext->first;
    if (ext->second >= 0.2 || ext->first <= -0.2 || !ExtentFits(*ext, opt)) {
      std::snprintf(buf, sizeof buf,
                    "the object is %.1f mm wide along the closing axis; the gripper opens %.1f mm (with %.1f mm "
                    "clearance a side)",
                    width * 1000, opt.gripper.max_opening_m * 1000, opt.gripper.clearance_m * 1000);
      out->report.infeasible_reason = buf;
    } else {
      out->report.feasible = true;
    }
  }
  out->quality = EvaluateGrasp(scene, x, opt);
  out->quality.force_closure = out->quality.force_closure && out->report.feasible;

  // 3-D grasp in the camera frame.
  Grasp3D& g = out->grasp3d;
  g.contact1_m = map.TableToCamera(p1);
  g.contact2_m = map.TableToCamera(p2);
  g.center_m = 0.5 * (g.contact1_m + g.contact2_m);
  g.closing_axis = (map.camera_from_table.linear() * u_t).normalized();
  g.approach = (map.camera_from_table.linear() * Eigen::Vector3d(0, 0, -1)).normalized();
  g.opening_mm = 2 * x[3] * 1000;
  g.approach_depth_mm = (top - zg) * 1000;
  g.grasp_height_mm = zg * 1000;

  // Refined rectangle: the centre seen at the object's top, the opening the gripper uses (contacts plus clearance).
  const auto project = [&](const Eigen::Vector3d& p_t) { return scene.intrinsics.Project(map.TableToCamera(p_t)); };
  const Eigen::Vector3d mid = 0.5 * (p1 + p2);
  const Eigen::Vector3d top_c(mid.x(), mid.y(), top);
  const double half_open = x[3] + opt.gripper.clearance_m;
  const Eigen::Vector2d pc = project(top_c), pa = project(top_c + half_open * u_t), pb = project(top_c - half_open * u_t);
  const Eigen::Vector2d d = pa - pb;
  out->rect.x = pc.x();
  out->rect.y = pc.y();
  out->rect.theta = WrapAngle(std::atan2(-d.y(), d.x()));
  out->rect.w = d.norm();
  // h: the gripper's plate as seen at the object's top (the rectangle is the gripper's footprint).
  const Eigen::Vector3d v_top(-uy, ux, 0);
  out->rect.h = (project(top_c + 0.5 * opt.gripper.plate_size_m * v_top) -
                project(top_c - 0.5 * opt.gripper.plate_size_m * v_top)).norm();
}

}  // namespace

RefinedGrasp MeasureInput(const PreparedScene& scene, const GraspRect& input, const RefineOptions& opt) {
  opt.Check();
  RefinedGrasp out;
  out.rect = input;
  const auto lifted = LiftRect(scene, input);
  if (!lifted || !scene.map->Contains((*lifted)[0], (*lifted)[1], 0.02)) {
    out.report.infeasible_reason = "the rectangle's centre is outside the image or the table's height map";
    return out;
  }
  double x[4] = {(*lifted)[0], (*lifted)[1], (*lifted)[2], (*lifted)[3]};
  CloseOntoObject(*scene.map, opt, x);
  Describe(scene, opt, x, &out);
  out.rect = input;
  return out;
}

namespace {

// The search box of both steps around the measured input: the centre within global_box_sigmas of its uncertainty
// (kept on the height map), the angle within as many sigmas (at most a quarter turn), the half opening within the
// gripper's range.
struct SearchBox {
  double lo[4], hi[4];
};

// A point the global step evaluated: its cost and (X, Y, phi, s).
struct Evaluated {
  double cost;
  double x[4];
};

// Global step: DIRECT-L over (X, Y, phi) in the box; for each, the half opening that just clears the object along
// that closing line (marching the outline from the open jaws), so the search needs no fourth dimension and every
// point it tries is a grasp that touches. x is the start and receives the best point (the start itself unless the
// search found a lower cost); report gets cost_global and global_evaluations; `evaluated` every point tried.
void GlobalStep(const GraspProblem& problem, const HeightMap& map, const RefineOptions& opt, const SearchBox& box,
                double reach, double* x, RefineReport* report, std::vector<Evaluated>* evaluated) {
  double best[4] = {x[0], x[1], x[2], x[3]};
  double best_cost = report->cost_initial;
  if (opt.global_evaluations > 0) {
    nlopt::opt glob(nlopt::GN_DIRECT_L, 3);
    glob.set_lower_bounds(std::vector<double>(box.lo, box.lo + 3));
    glob.set_upper_bounds(std::vector<double>(box.hi, box.hi + 3));
    glob.set_maxeval(opt.global_evaluations);
    struct Ctx {
      const GraspProblem* p;
      const HeightMap* map;
      double s_fallback, s_lo, s_hi, reach;
      int evals;
      std::vector<Evaluated>* evaluated;
    } ctx{&problem, &map, x[3], box.lo[3], box.hi[3], reach, 0, evaluated};
    const auto half_opening = [](const Ctx& c, const double* v) {
      const auto ext = ObjectExtent(*c.map, v[0], v[1], v[2], c.reach);
      const double s = ext ? std::max(-ext->first, ext->second) : c.s_fallback;
      return std::clamp(s, c.s_lo, c.s_hi);
    };
    glob.set_min_objective(
        [](unsigned, const double* v, double*, void* data) {
          auto* c = static_cast<Ctx*>(data);
          ++c->evals;
          const auto ext = ObjectExtent(*c->map, v[0], v[1], v[2], c->reach);
          const double s = std::clamp(ext ? std::max(-ext->first, ext->second) : c->s_fallback, c->s_lo, c->s_hi);
          const double p[4] = {v[0], v[1], v[2], s};
          const double cost = c->p->Evaluate(p).Total();
          c->evaluated->push_back({cost, {p[0], p[1], p[2], p[3]}});
          return cost;
        },
        &ctx);
    std::vector<double> v(x, x + 3);
    double f = 0;
    try {
      glob.optimize(v, f);
    } catch (const nlopt::roundoff_limited&) {
      // DIRECT stops on round-off; the best point so far is still valid.
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("refine: the global step failed: ") + e.what());
    }
    report->global_evaluations = ctx.evals;
    if (f < best_cost) {
      best_cost = f;
      best[0] = v[0];
      best[1] = v[1];
      best[2] = v[2];
      best[3] = half_opening(ctx, v.data());
    }
  }
  report->cost_global = best_cost;
  std::copy(best, best + 4, x);
}

// Local solve: Ceres on the residuals of residuals.h from x, within the box; x receives the solution and report
// the convergence, the iterations, the final cost and its shares, largest first.
void LocalSolve(const GraspProblem& problem, const RefineOptions& opt, const SearchBox& box, double* x,
                RefineReport* report) {
  ceres::Problem cp;
  problem.AddTo(&cp, x, box.lo, box.hi);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.function_tolerance = 1e-9;
  so.parameter_tolerance = 1e-10;
  // With bounds Ceres follows each successful trust-region step with a projected Armijo line search; quadratic
  // interpolation needs only the cost at its trial points (Ceres' default, cubic, differentiates every trial,
  // which was half of the local solve's time) and measured as well on the bench.
  so.line_search_interpolation_type = ceres::QUADRATIC;
  ceres::Solver::Summary sum;
  ceres::Solve(so, &cp, &sum);
  report->converged = sum.termination_type == ceres::CONVERGENCE;
  report->iterations = static_cast<int>(sum.iterations.size()) - 1;
  const Costs fc = problem.Evaluate(x);
  report->cost_final = fc.Total();
  report->shares = {{"edge", fc.edge}, {"antipodal", fc.antipodal}, {"clearance", fc.clearance}, {"prior", fc.prior}};
  std::sort(report->shares.begin(), report->shares.end(),
            [](const ResidualShare& a, const ResidualShare& b) { return a.cost > b.cost; });
  report->dominant = report->shares.front().name;
}

// Restarts: when the local solve from the global step's best point ends outside force closure (the costs' lowest
// point is not always a grasp that holds: a narrow cone, a shadowed edge), the local solve starts again from the
// global step's next-best points, skipping any within half a sigma (centre and angle) of a start already tried, at
// most opt.restarts times; the first solution in force closure replaces x (and the report's solve fields). x is
// left as it was when none is. Either way `out` describes x on return.
void Restart(const PreparedScene& scene, const GraspProblem& problem, const RefineOptions& opt, const SearchBox& box,
             const double* first_start, double sigma_c, double sigma_phi, std::vector<Evaluated> evaluated, double* x,
             RefinedGrasp* out) {
  Describe(scene, opt, x, out);
  if (out->quality.force_closure) return;
  std::sort(evaluated.begin(), evaluated.end(), [](const Evaluated& a, const Evaluated& b) { return a.cost < b.cost; });
  std::vector<std::array<double, 3>> tried = {{first_start[0], first_start[1], first_start[2]}};
  const auto near_tried = [&](const double* p) {
    for (const auto& t : tried)
      if (std::hypot(p[0] - t[0], p[1] - t[1]) < 0.5 * sigma_c && std::fabs(p[2] - t[2]) < 0.5 * sigma_phi) return true;
    return false;
  };
  for (const Evaluated& e : evaluated) {
    if (out->report.restarts >= opt.restarts) break;
    if (near_tried(e.x)) continue;
    tried.push_back({e.x[0], e.x[1], e.x[2]});
    ++out->report.restarts;
    double y[4] = {e.x[0], e.x[1], e.x[2], e.x[3]};
    RefineReport rep = out->report;
    LocalSolve(problem, opt, box, y, &rep);
    RefinedGrasp probe;
    probe.report = rep;
    Describe(scene, opt, y, &probe);
    if (probe.quality.force_closure) {
      std::copy(y, y + 4, x);
      *out = probe;
      return;
    }
  }
}

// Centring along the face. The residuals fix the contacts across the jaws (edges, normals) but not where along the
// jaws' plate direction v the grasp sits: on a bottle's body or a box's side every position along the face is an
// equally good minimum, and the solution would follow wherever the input happened to be (or wherever DIRECT's
// sampling landed). When the solution is in force closure, the grasp is slid along v, in steps of 1 mm, closing the
// jaws onto the object at each line, both ways until it stops being a feasible grasp in force closure (a gap of up
// to kMaxGap steps is crossed: real depth's noise flips the verdict of single lines); the grasp moves to the middle of
// that stretch, the point of the face with the most room on both sides, which does not depend on the input (and,
// for an object of even density, the one that twists least under its weight). The stretch is looked for at most
// reach_m each way. Returns whether x moved.
bool CentreAlongFace(const PreparedScene& scene, const RefineOptions& opt, double reach_m, double* x) {
  constexpr double kStep = 0.001;
  constexpr int kMaxGap = 2;
  const HeightMap& map = *scene.map;
  const double vx = -std::sin(x[2]), vy = std::cos(x[2]);
  // The grasp slid by t along v, its plates closed onto the object the way the edge residual sees contact: each
  // plate moved along the closing axis by its smallest signed distance over the plate (a few passes, as the touching
  // point may change), then the same verdict as the report's: feasible (the object's extent fits) and in force closure.
  const JawEdgeResidual plate_pos(&map, 1, opt.gripper.plate_size_m, opt.edge_samples, 1.0, 1.0);
  const JawEdgeResidual plate_neg(&map, -1, opt.gripper.plate_size_m, opt.edge_samples, 1.0, 1.0);
  const double reach = JawReach(opt);
  // Each plate is brought to the gap it has at the solution, not to contact: the solver's grasp stands off the
  // outline by what the edge and clearance residuals agreed on, and on a ragged real outline a plate pressed to
  // zero distance has object cells just outside it (no clearance: not in force closure), so the solution itself
  // would not "hold" and no stretch would be found (half the grasps in force closure on the real frames).
  double gap_pos[2], gap_neg[2];
  plate_pos(x, gap_pos);
  plate_neg(x, gap_neg);
  const auto holds = [&](double t, double* out) {
    double p[4] = {x[0] + t * vx, x[1] + t * vy, x[2], x[3]};
    if (!map.Contains(p[0], p[1], 0.01)) return false;
    const double ux = std::cos(p[2]), uy = std::sin(p[2]);
    for (int pass = 0; pass < 3; ++pass) {
      double rp[2], rn[2];
      plate_pos(p, rp);
      plate_neg(p, rn);
      const double dp = rp[0] - gap_pos[0], dn = rn[0] - gap_neg[0];
      const double shift = 0.5 * (dn - dp);  // towards the side whose gap grew
      p[0] += shift * ux;
      p[1] += shift * uy;
      p[3] -= 0.5 * (dp + dn);
      if (!(p[3] >= kMinHalfOpeningM && p[3] <= MaxHalfOpening(opt))) return false;
    }
    const auto ext = ObjectExtent(map, p[0], p[1], p[2], reach);
    if (!ext || !ExtentFits(*ext, opt)) return false;
    if (!EvaluateGrasp(scene, p, opt).force_closure) return false;
    if (out) std::copy(p, p + 4, out);
    return true;
  };
  if (!holds(0, nullptr)) return false;
  double end[2] = {0, 0};
  for (int side = 0; side < 2; ++side) {
    const double dir = side == 0 ? 1.0 : -1.0;
    int gap = 0;
    for (double t = kStep; t <= reach_m; t += kStep) {
      if (holds(dir * t, nullptr)) {
        end[side] = dir * t;
        gap = 0;
      } else if (++gap > kMaxGap) {
        break;
      }
    }
  }
  const double t_mid = 0.5 * (end[0] + end[1]);
  if (std::fabs(t_mid) < 0.5 * kStep) return false;
  double moved[4];
  // The middle of a stretch with gaps may itself be a gap: take the nearest line that holds.
  for (int k = 0; k <= kMaxGap; ++k)
    for (double sign : {1.0, -1.0})
      if (holds(t_mid + sign * k * kStep, moved)) {
        std::copy(moved, moved + 4, x);
        return true;
      }
  return false;
}

// Acceptance: a refinement that ends without force closure replaces the input only when it is still a feasible
// grasp and the input, measured as it stands (start: its closing line onto the object's extent), is no better;
// otherwise the input is returned as it stands, with its verdict and the solver's report, so that refinement never
// trades a good grasp for a doubtful one. On approximate geometry (a range image through nominal intrinsics) only a
// verified grasp may replace one.
void Accept(const PreparedScene& scene, const RefineOptions& opt, const GraspRect& input, const double* start,
            RefinedGrasp* out) {
  out->report.refined = true;
  if (!out->quality.force_closure) {
    RefinedGrasp kept = *out;
    Describe(scene, opt, start, &kept);
    kept.rect = input;
    kept.report.refined = false;
    if (kept.quality.force_closure || !out->report.feasible || scene.approximate) *out = kept;
  }
}

}  // namespace

RefinedGrasp Refine(const PreparedScene& scene, const GraspRect& input, const RefineOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  opt.Check();
  RefinedGrasp out;
  out.rect = input;
  const HeightMap& map = *scene.map;
  const auto lifted = LiftRect(scene, input);
  if (!lifted) {
    out.report.infeasible_reason = "the rectangle's centre is outside the image or has no depth";
    return out;
  }
  double x[4] = {(*lifted)[0], (*lifted)[1], (*lifted)[2], (*lifted)[3]};
  if (!map.Contains(x[0], x[1], 0.02)) {
    out.report.infeasible_reason = "the rectangle's centre lies outside the table's height map";
    return out;
  }
  // Metres per pixel at the candidate, for the pixel-valued uncertainty.
  const double z_c = scene.z_filled.at<float>(static_cast<int>(std::lround(input.y)), static_cast<int>(std::lround(input.x)));
  const double m_per_px = z_c / std::min(scene.intrinsics.fx, scene.intrinsics.fy);
  const double sigma_c = opt.sigma_center_px * m_per_px;
  const double sigma_phi = opt.sigma_angle_deg * kPi / 180;
  const double sigma_s = std::max(opt.sigma_opening_frac * x[3], 0.003);
  const double s_max = MaxHalfOpening(opt);
  const double prior_x[4] = {x[0], x[1], x[2], std::clamp(x[3], kMinHalfOpeningM, s_max)};
  const double reach = JawReach(opt);
  CloseOntoObject(map, opt, x);
  const double start[4] = {x[0], x[1], x[2], x[3]};  // the input as measured: its closing line, the object's extent
  const double k = opt.global_box_sigmas;
  SearchBox box = {{x[0] - k * sigma_c, x[1] - k * sigma_c, x[2] - std::min(k * sigma_phi, kPi / 2), kMinHalfOpeningM},
                   {x[0] + k * sigma_c, x[1] + k * sigma_c, x[2] + std::min(k * sigma_phi, kPi / 2), s_max}};
  double* lo = box.lo;
  double* hi = box.hi;
  for (int i = 0; i < 2; ++i) {  // stay on the map
    lo[i] = std::max(lo[i], i == 0 ? map.x0 + 0.01 : map.y0 + 0.01);
    hi[i] = std::min(hi[i], i == 0 ? map.x0 + (map.cols - 1) * map.res - 0.01 : map.y0 + (map.rows - 1) * map.res - 0.01);
    if (lo[i] > hi[i]) lo[i] = hi[i] = std::clamp(x[i], hi[i], lo[i]);
    x[i] = std::clamp(x[i], lo[i], hi[i]);
  }
  GraspProblem problem(&map, opt, prior_x, sigma_c, sigma_phi, sigma_s);
  out.report.cost_initial = problem.Evaluate(x).Total();

  std::vector<Evaluated> evaluated;
  GlobalStep(problem, map, opt, box, reach, x, &out.report, &evaluated);
  const double first_start[4] = {x[0], x[1], x[2], x[3]};
  LocalSolve(problem, opt, box, x, &out.report);
  bool described = false;  // whether `out` describes x (Describe is not repeated for the same point)
  if (opt.restarts > 0) {
    Restart(scene, problem, opt, box, first_start, sigma_c, sigma_phi, std::move(evaluated), x, &out);
    described = true;
  }
  if (opt.centre_along_face) {
    double centred[4] = {x[0], x[1], x[2], x[3]};
    if (CentreAlongFace(scene, opt, opt.face_reach_m, centred)) {
      // Polish where it landed: the same residuals with the prior moved there, so the local solve settles the
      // contacts and the angle without pulling the grasp back along the face.
      GraspProblem polish(&map, opt, centred, sigma_c, sigma_phi, sigma_s);
      SearchBox around = box;
      for (int i = 0; i < 2; ++i) {
        around.lo[i] = std::min(around.lo[i], centred[i]);
        around.hi[i] = std::max(around.hi[i], centred[i]);
      }
      RefineReport polished = out.report;
      LocalSolve(polish, opt, around, centred, &polished);
      Describe(scene, opt, centred, &out);
      described = out.quality.force_closure;
      if (out.quality.force_closure) {
        std::copy(centred, centred + 4, x);
        out.report.iterations += polished.iterations;
        out.report.converged = polished.converged;
        out.report.centred_along_face = true;
      }
    }
  }
  if (!described) Describe(scene, opt, x, &out);
  Accept(scene, opt, input, start, &out);
  out.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace grasp::refine
