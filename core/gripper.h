// A parallel-jaw gripper's geometry, shared by the synthetic labels and the refiner.
//
// Default: the Dobot Magician's gripper kit, a pneumatic open/close gripper: it opens fully and closes until the
// jaws meet the object, so its opening is checked against the object, never commanded. The values are nominal
// (the kit's stroke about 27.5 mm; fingers measured off the kit's drawings are not published): every one is
// configuration (`--gripper FILE.json` with any of these keys; gripper_io.h reads and writes it).
#pragma once

#include <filesystem>
#include <string>

namespace grasp {

struct GripperModel {
  double max_opening_m = 0.0275;   // distance between the jaws' inner faces when open
  double finger_width_m = 0.010;   // a jaw's thickness along the closing axis
  double plate_size_m = 0.015;     // a jaw's extent across the closing axis (the rectangle's h)
  double finger_length_m = 0.025;  // how far the fingers reach below the gripper's body
  double clearance_m = 0.004;      // free space wanted on each side of the object when open
  double finger_depth_m = 0.015;   // how far below the object's top the fingers close (at most half its height)
  void Check(const std::string& where = "gripper") const;  // throws InputError naming the bad key
  // The height above the table at which the fingers close on an object whose top is at `top_m`.
  double GraspHeight(double top_m) const;
};

// Every dimension equal.
bool operator==(const GripperModel& a, const GripperModel& b);
inline bool operator!=(const GripperModel& a, const GripperModel& b) { return !(a == b); }
// The keys whose values differ, with both values: "max_opening_m 0.0275 / 0.085, clearance_m 0.004 / 0.006".
std::string GripperDifferences(const GripperModel& a, const GripperModel& b);

}  // namespace grasp
