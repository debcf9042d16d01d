// Judging a grasp against a synthetic scene's exact geometry (scene.json), not against any estimate from depth:
// the distance to the nearest member of an object's grasp family, and force closure from the true surfaces.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include <grasp/sim/synth.h>

namespace grasp::sim {

// A top-down grasp in the scene's table frame.
struct TableGrasp {
  Eigen::Vector3d center;  // the closing line's midpoint; z is the closing height above the table
  Eigen::Vector3d axis;    // horizontal unit closing axis
  double opening_m = 0;    // contact separation (or the jaws' opening, for a grasp not yet closed)
};

struct FamilyError {
  int object = -1;       // index into scene.objects
  int family = -1;       // index into that object's families
  double center_m = 0;   // horizontal distance to the family's centre segment (or point)
  double angle_rad = 0;  // to the family's closing axis modulo pi; 0 for a revolute family
  double width_m = 0;    // |opening - the object's width between the contacts|
};

// The family member nearest to the grasp over every graspable object (by centre distance plus angle, 1 degree
// counted as 1 mm). nullopt when the scene has no family.
std::optional<FamilyError> NearestFamily(const SynthScene& scene, const TableGrasp& g);

struct ExactClosure {
  bool force_closure = false;
  std::string why;                        // the reason when not
  double width_m = 0;                     // true contact separation
  double angle1_rad = 0, angle2_rad = 0;  // contact normals against the closing axis
};

// Closes parallel jaws from the gripper's full opening along the grasp's line at its height: the first surfaces
// met on each side are the contacts. Force closure when both are on one object, both true normals lie within the
// friction cone (atan mu) of the closing axis, the open fingers collide with nothing (JawsFree) and the contacts
// are inside the opening.
ExactClosure ExactForceClosure(const SynthScene& scene, const TableGrasp& g, const GripperModel& gripper, double mu);

}  // namespace grasp::sim
