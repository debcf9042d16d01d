#include <grasp/core/gripper.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp {

namespace {
std::string Fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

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
    if (a.*m != b.*m) out += (out.empty() ? "" : ", ") + std::string(key) + " " + Fmt(a.*m) + " / " + Fmt(b.*m);
  return out;
}

nlohmann::json ToJson(const GripperModel& g) {
  return {{"max_opening_m", g.max_opening_m}, {"finger_width_m", g.finger_width_m},
          {"plate_size_m", g.plate_size_m},   {"finger_length_m", g.finger_length_m},
          {"clearance_m", g.clearance_m},     {"finger_depth_m", g.finger_depth_m}};
}

GripperModel GripperFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  j.Object({"max_opening_m", "finger_width_m", "plate_size_m", "finger_length_m", "clearance_m", "finger_depth_m"});
  GripperModel g;
  // Metres: above half a metre no gripper of this toolkit reaches, so millimetres were meant.
  const NumberRange metres = NumberRange::Positive(0.5);
  j.Get("max_opening_m", &g.max_opening_m, metres);
  j.Get("finger_width_m", &g.finger_width_m, metres);
  j.Get("plate_size_m", &g.plate_size_m, metres);
  j.Get("finger_length_m", &g.finger_length_m, metres);
  j.Get("clearance_m", &g.clearance_m, NumberRange::NonNegative(0.5));  // 0: no margin wanted
  j.Get("finger_depth_m", &g.finger_depth_m, metres);
  if (g.finger_depth_m > g.finger_length_m)
    where.Key(j.Has("finger_depth_m") ? "finger_depth_m" : "finger_length_m")
        .Fail("finger_depth_m (" + Fmt(g.finger_depth_m) + ") cannot exceed finger_length_m (" +
              Fmt(g.finger_length_m) + ")");
  g.Check(where.ToString());
  return g;
}

GripperModel LoadGripper(const std::filesystem::path& path) {
  return GripperFromJson(ReadJsonFile(path), path.string());
}

}  // namespace grasp
