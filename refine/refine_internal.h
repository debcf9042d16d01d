// Internal to grasp::refine (not installed): what the refiner's sources share. The refiner (refiner.h) is split
// along its structure: the scene and the rectangle's lift to the table frame (refine_scene.cc), the problem and the
// grasp's description (refine_problem.cc), the global step, the local solve, the restarts and the centring along
// the face (refine_steps.cc), and the chain that runs them (refiner.cc).
#pragma once

#include <utility>
#include <vector>

#include <ceres/ceres.h>

#include <grasp/refine/refiner.h>
#include <grasp/refine/residuals.h>

namespace grasp::refine::detail {

constexpr double kSigmaEdgeM = 0.0005;   // edge residual scale
constexpr double kInsideWeight = 3.0;    // a jaw cutting into the object costs three times one resting outside
constexpr double kSigmaSin = 0.02;       // alignment scale (sin of the contact angle, about 1 degree)
constexpr double kSigmaCone = 0.02;      // outside the friction cone
constexpr double kSigmaClearM = 0.001;   // clearance scale
constexpr double kClearMarginM = 0.001;  // fingers close this far above what lies under their path
constexpr double kMinHalfOpeningM = 0.0005;

struct Costs {
  double edge = 0, antipodal = 0, clearance = 0, prior = 0;
  double Total() const { return edge + antipodal + clearance + prior; }
};

// The refiner's problem: residual functors, their robust losses and the same cost evaluated in plain doubles for
// the derivative-free global step.
class GraspProblem {
 public:
  GraspProblem(const HeightMap* map, const RefineOptions& opt, const double* prior_x, double sigma_c, double sigma_phi,
               double sigma_s)
      : edge_{JawEdgeResidual(map, 1, opt.gripper.plate_size_m, opt.edge_samples, kSigmaEdgeM, kInsideWeight),
              JawEdgeResidual(map, -1, opt.gripper.plate_size_m, opt.edge_samples, kSigmaEdgeM, kInsideWeight)},
        anti_{
            AntipodalResidual(map, 1, opt.friction_mu, kSigmaSin, kSigmaCone, opt.normal_window_m, opt.normal_samples),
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
    problem->AddResidualBlock(new PriorResidual(prior_x_, prior_sigma_[0], prior_sigma_[1], prior_sigma_[2]), nullptr,
                              x);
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

// The largest half contact separation the gripper takes with its clearance on both sides.
inline double MaxHalfOpening(const RefineOptions& opt) {
  return 0.5 * opt.gripper.max_opening_m - opt.gripper.clearance_m;
}
// How far from the grasp centre the open fingers' outer faces reach.
inline double JawReach(const RefineOptions& opt) {
  return 0.5 * opt.gripper.max_opening_m + opt.gripper.finger_width_m;
}
// Whether an object extent along the closing line fits between the open jaws with the clearance on both sides.
bool ExtentFits(const std::pair<double, double>& ext, const RefineOptions& opt);

// Whether the object met along x's closing line (marching in from the open jaws, JawReach) fits between them with
// the clearance on both sides: the feasibility a grasp of the set and a step of the centring along the face test.
bool FitsBetweenJaws(const HeightMap& map, const RefineOptions& opt, const double* x);

// Closes the jaws along x's line: the half opening becomes the object's extent there and the centre its middle
// (the contacts' midpoint), when the line meets an object; the half opening is kept within the gripper's range.
void CloseOntoObject(const HeightMap& map, const RefineOptions& opt, double* x);

// EvaluateGrasp (refiner.h); with contacts_first, the clearance under the fingers' path is measured only when the
// contacts pass (their angles in the friction cone, the plates at the outline), NaN otherwise: the set's grasps that
// cannot hold skip the most expensive part.
GraspQuality EvaluateGrasp(const PreparedScene& scene, const double* x, const RefineOptions& opt, bool contacts_first);

// Everything that follows from a table-frame grasp x: feasibility, quality, the 3-D grasp and the rectangle.
void Describe(const PreparedScene& scene, const RefineOptions& opt, const double* x, RefinedGrasp* out);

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
                double reach, double* x, RefineReport* report, std::vector<Evaluated>* evaluated);

// Local solve: Ceres on the residuals of residuals.h from x, within the box; x receives the solution and report
// the convergence, the iterations, the final cost and its shares, largest first.
void LocalSolve(const GraspProblem& problem, const RefineOptions& opt, const SearchBox& box, double* x,
                RefineReport* report);

// Restarts: when the local solve from the global step's best point ends outside force closure (the costs' lowest
// point is not always a grasp that holds: a narrow cone, a shadowed edge), the local solve starts again from the
// global step's next-best points, skipping any within half a sigma (centre and angle) of a start already tried, at
// most opt.restarts times; the first solution in force closure replaces x (and the report's solve fields). x is
// left as it was when none is. Either way `out` describes x on return.
void Restart(const PreparedScene& scene, const GraspProblem& problem, const RefineOptions& opt, const SearchBox& box,
             const double* first_start, double sigma_c, double sigma_phi, std::vector<Evaluated> evaluated, double* x,
             RefinedGrasp* out);

// Brings each plate of x to the given gap from the object (its softmin signed distance over the plate, the edge
// residual's view of contact), moving the centre along the closing axis and changing the half opening: three passes,
// as the touching point along the plate may change. False when the half opening leaves the gripper's range (up to
// max_half; 0: MaxHalfOpening).
bool ClosePlates(const HeightMap& map, const RefineOptions& opt, double gap_pos, double gap_neg, double* p,
                 double max_half = 0);

// Centring along the face. The residuals fix the contacts across the jaws (edges, normals) but not where along the
// jaws' plate direction v the grasp sits: on a bottle's body or a box's side every position along the face is an
// equally good minimum, and the solution would follow wherever the input happened to be (or wherever DIRECT's
// sampling landed). When the solution is in force closure, the grasp is slid along v, in steps of 1 mm, closing the
// jaws onto the object at each line, both ways until it stops being a feasible grasp in force closure (a gap of up
// to kMaxGap steps is crossed: real depth's noise flips the verdict of single lines); the grasp moves to the middle of
// that stretch, the point of the face with the most room on both sides, which does not depend on the input (and,
// for an object of even density, the one that twists least under its weight). The stretch is looked for at most
// reach_m each way. Returns whether x moved.
bool CentreAlongFace(const PreparedScene& scene, const RefineOptions& opt, double reach_m, double* x);

// A grasp of the set (grasp_set.h) polished by the local solve; `out` describes the result.
void FromGraspSet(const PreparedScene& scene, const RefineOptions& opt, const GraspSetMember& m, RefinedGrasp* out);

// Acceptance: a refinement that ends without force closure replaces the input only when it is still a feasible
// grasp and the input, measured as it stands (start: its closing line onto the object's extent), is no better;
// otherwise the input is returned as it stands, with its verdict and the solver's report, so that refinement never
// trades a good grasp for a doubtful one. On approximate geometry (a range image through nominal intrinsics) only a
// verified grasp may replace one.
void Accept(const PreparedScene& scene, const RefineOptions& opt, const GraspRect& input, const double* start,
            RefinedGrasp* out);

}  // namespace grasp::refine::detail
