// The JSON of a gripper (gripper_io.h): writing its dimensions, and reading them from an object or a file with
// every value checked.
#include <grasp/core/gripper_io.h>

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/core/text.h>

namespace grasp {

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
        .Fail("finger_depth_m (" + ShortNumber(g.finger_depth_m) + ") cannot exceed finger_length_m (" +
              ShortNumber(g.finger_length_m) + ")");
  g.Check(where.ToString());
  return g;
}

GripperModel LoadGripper(const std::filesystem::path& path) {
  return GripperFromJson(ReadJsonFile(path), path.string());
}

}  // namespace grasp
