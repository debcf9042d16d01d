// The refiner's steps: the global step, the local solve, the restarts and the centring along the face.
#include <grasp/refine/refiner.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <ceres/ceres.h>
#include <nlopt.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/refine/refine_internal.h>

namespace grasp::refine {

namespace detail {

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

bool ClosePlates(const HeightMap& map, const RefineOptions& opt, double gap_pos, double gap_neg, double* p,
                 double max_half) {
  if (!(max_half > 0)) max_half = MaxHalfOpening(opt);
  const JawEdgeResidual plate_pos(&map, 1, opt.gripper.plate_size_m, opt.edge_samples, 1.0, 1.0);
  const JawEdgeResidual plate_neg(&map, -1, opt.gripper.plate_size_m, opt.edge_samples, 1.0, 1.0);
  const double ux = std::cos(p[2]), uy = std::sin(p[2]);
  for (int pass = 0; pass < 3; ++pass) {
    double rp[2], rn[2];
    plate_pos(p, rp);
    plate_neg(p, rn);
    const double dp = rp[0] - gap_pos, dn = rn[0] - gap_neg;
    const double shift = 0.5 * (dn - dp);  // towards the side whose gap grew
    p[0] += shift * ux;
    p[1] += shift * uy;
    p[3] -= 0.5 * (dp + dn);
    if (!(p[3] >= kMinHalfOpeningM && p[3] <= max_half)) return false;
  }
  return true;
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
    if (!ClosePlates(map, opt, gap_pos[0], gap_neg[0], p)) return false;
    if (!FitsBetweenJaws(map, opt, p)) return false;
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

}  // namespace detail

}  // namespace grasp::refine
