// The grasp set: for each object on the table, a deterministic, dense set of grasps from the object's own geometry,
// each scored once; the refiner (refiner.h) takes a candidate rectangle to the best grasp of the set near it, so that
// its answer depends on where the candidate lies only through which grasp of the set is nearest, not through where
// a solver happened to stop.
//
// Objects: the connected components (8-neighbour) of the height map's object cells (the signed distance field's
// inside, height_map.h), sampled on a grid of `cell_m`, cut where the surface is steep (max_slope) and parted where
// two objects touch (split_depth_m: erosion until a component falls into parts that each outlast the neck). Per object and closing direction (every `angle_step_deg`
// over half a turn) the object's cells are cut into lines across the closing axis every `line_step_m`; each line's
// cells split into runs where they leave a gap (a handle beside a body, two parts of a concave outline), and every run
// no longer than the gripper opens gives one grasp: its middle, closed onto the object along the line (the contacts
// where the closing line leaves the outline), then each plate brought to `standoff_m` from the outline over the
// plate's width (where the plate first touches, not where its middle line does), measured as the refiner's report
// measures (force closure, the contact angles, the clearance under the fingers' path). A grasp is kept when it is feasible and in force closure.
// Its score (higher is better), each term clamped to [0, 1]:
//   margin:   (friction cone half-angle - the worse contact angle) / the half-angle: 1 for contacts along the
//             faces' normals (unclamped below it: a grasp turned 6 degrees off a box's faces scores less)
//   clearance: the smallest free margin under the fingers' path / clearance_full_mm
//   centring: the shorter of the two stretches of neighbouring lines (same direction, contacts within
//             `face_join_m` of its own) that also hold, over the longer one (at least centring_full_mm): 1 in the
//             middle of a long face, falling towards its ends; short faces score less
//   room:     the opening left beyond the object and the clearances (per side) / room_full_mm
//   angle:    the share of the two neighbouring directions at which the grasp's line still holds
//   centroid: 1 - the distance from the object's centroid (of its cells) over the farthest cell's: a grasp near
//             the middle of the object twists it least under its weight
// weighted by the weights below.
//
// Neighbourhood of a candidate (its centre, angle and width): set grasps whose centre lies within
// `neighbourhood_sigmas` x the refiner's sigma_center_px (converted to metres at the candidate) of the candidate's,
// whose closing direction is within `neighbourhood_sigmas` x sigma_angle_deg of its own (mod 180 degrees), any
// opening the gripper takes (a detector's width is its least reliable output: it is not a constraint). Grasps in
// force closure rank above the others; when none in the neighbourhood is, the best in force closure within
// `wide_sigmas` at any angle is taken instead. The candidate goes to the best of its neighbourhood, then from there to the best of that grasp's neighbourhood on the
// same object whose direction stays within the neighbourhood's angle of the first grasp's and whose centre stays
// within `climb_sigmas` of the candidate's, until the best is where it stands (a local maximum of the score at the
// neighbourhood's scale), at most `max_climb` steps: a grasp moves to the better part of its face, not across the
// object.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <grasp/detect/grasp_record.h>

namespace grasp::refine {

class HeightMap;
struct RefineOptions;
struct PreparedScene;

struct GraspSetOptions {
  double cell_m = 0.002;        // grid of the objects' cells
  double line_step_m = 0.002;   // spacing of the lines across the closing axis
  double angle_step_deg = 7.5;  // spacing of the closing directions
  double neighbourhood_sigmas = 2.5;
  double wide_sigmas =
      6;  // where nothing holds in the neighbourhood: any angle within this many centre sigmas (0: off)
  int max_climb = 30;
  double climb_sigmas = 5;  // the climb stays within this many centre sigmas of the candidate
  double face_join_m = 0.004;
  double standoff_m = 0.0005;  // each plate this far from the outline (softmin over the plate) before it is measured
  double clearance_full_mm = 5, centring_full_mm = 10, room_full_mm = 8;
  double w_margin = 2.0, w_clearance = 0.5, w_centring = 1.5, w_room = 0.5, w_angle = 0.5, w_centroid = 1.0;
  double max_object_m2 = 0.1;  // larger components (a wall, the robot) are not objects to grasp: no set
  double max_slope = 2.0;      // cells where the height changes faster (per metre, to a neighbour) part objects
  // Objects that touch are parted where the neck between them is this much thinner (each side) than both parts
  // (SplitTouching in grasp_set.cc: erosion until the component falls apart; 0: not parted).
  double split_depth_m = 0.004;
  void Check() const;  // throws InputError naming the option out of range
};

struct GraspSetMember {
  double x[4] = {0, 0, 0, 0};  // (X, Y, phi, s) in the height map's table frame, s half the contact separation
  GraspQuality quality;
  int object = 0;  // component label
  double margin_deg = 0, centring_mm = 0, centring = 0, room_mm = 0, angle_support = 0, centroid = 0;
  double score = 0;
};

struct GraspSetObject {
  int label = 0;
  int cells = 0;
  double area_m2 = 0;
  double box[4] = {0, 0, 0, 0};  // X min, Y min, X max, Y max (table frame)
  double centroid[2] = {0, 0};   // of its cells (table frame)
  double radius_m = 0;           // the farthest cell from the centroid
  bool too_large = false;
};

// Built lazily: the components on first use, each object's grasps the first time a candidate comes near it, and
// shared by every candidate of the frame (thread-safe). The options of the first use are kept; a later use with
// other gripper, friction or set options rebuilds.
class GraspSet {
 public:
  // The best grasp of the set for a table-frame start (X, Y, phi, s) by the neighbourhood rule above; nullopt when
  // no grasp of the set lies in its neighbourhood. `radius_m` and `angle_rad` are the neighbourhood's half-sizes.
  std::optional<GraspSetMember> BestNear(const PreparedScene& scene, const RefineOptions& opt, const double* start,
                                         double radius_m, double angle_rad);
  // The objects and every grasp of the objects built so far (for overlays and tests); builds all when `all`.
  std::vector<GraspSetObject> Objects(const PreparedScene& scene, const RefineOptions& opt);
  std::vector<GraspSetMember> Members(const PreparedScene& scene, const RefineOptions& opt, int object);
  // Wall-clock milliseconds spent building the set so far (components and objects' grasps).
  double BuildMs();

 private:
  struct State;
  void Ensure(const PreparedScene& scene, const RefineOptions& opt);
  const std::vector<GraspSetMember>& BuildObject(const PreparedScene& scene, const RefineOptions& opt, int object);
  std::mutex mutex_;
  std::shared_ptr<State> state_;
};

}  // namespace grasp::refine
