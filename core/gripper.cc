#include <grasp/core/gripper.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include <grasp/core/io_util.h>
#include <grasp/core/text.h>

namespace grasp {

void GripperModel::Check(const std::string& where) const {
  const auto positive = [&](const char* key, double v) {
    if (!(std::isfinite(v) && v > 0)) throw InputError(where + ": " + key + " must be a positive number of metres");
  };
  positive("max_opening_m", max_opening_m);
  positive("finger_width_m", finger_width_m);
  positive("plate_size_m", plate_size_m);
  positive("finger_length_m", finger_length_m);
  positive("finger_depth_m", finger_depth_m);
  if (!(clearance_m >= 0)) throw InputError(where + ": clearance_m must be >= 0");
  if (max_opening_m > 0.5) throw InputError(where + ": max_opening_m above 0.5 m: metres expected, not mm?");
  if (finger_depth_m > finger_length_m) throw InputError(where + ": finger_depth_m cannot exceed finger_length_m");
}

double GripperModel::GraspHeight(double top_m) const { return std::max(top_m - finger_depth_m, top_m / 2); }

namespace {
// Every dimension of a gripper, by its key: what comparing two grippers walks.
constexpr std::pair<const char*, double GripperModel::*> kDimensions[] = {
    {"max_opening_m", &GripperModel::max_opening_m}, {"finger_width_m", &GripperModel::finger_width_m},
    {"plate_size_m", &GripperModel::plate_size_m},   {"finger_length_m", &GripperModel::finger_length_m},
    {"clearance_m", &GripperModel::clearance_m},     {"finger_depth_m", &GripperModel::finger_depth_m}};
}  // namespace

bool operator==(const GripperModel& a, const GripperModel& b) {
  for (const auto& [key, m] : kDimensions)
    if (a.*m != b.*m) return false;
  return true;
}

std::string GripperDifferences(const GripperModel& a, const GripperModel& b) {
  std::string out;
  for (const auto& [key, m] : kDimensions)
    if (a.*m != b.*m)
      out += (out.empty() ? "" : ", ") + std::string(key) + " " + ShortNumber(a.*m) + " / " + ShortNumber(b.*m);
  return out;
}

}  // namespace grasp
