#include <grasp/core/gripper.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <grasp/core/gripper_io.h>
#include <grasp/core/io_util.h>

namespace grasp {
namespace {

std::string ErrorOf(const nlohmann::json& j) {
  try {
    GripperFromJson(j, "g.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Gripper, JsonRoundTripsAndKeepsDefaultsForAbsentKeys) {
  GripperModel g;
  g.max_opening_m = 0.09;
  const GripperModel back = GripperFromJson(ToJson(g), "g.json");
  EXPECT_EQ(ToJson(back), ToJson(g));
  const GripperModel partial = GripperFromJson({{"max_opening_m", 0.05}}, "g.json");
  EXPECT_DOUBLE_EQ(partial.max_opening_m, 0.05);
  EXPECT_DOUBLE_EQ(partial.finger_width_m, GripperModel{}.finger_width_m);
}

TEST(Gripper, BadFilesNameTheFileAndTheKey) {
  EXPECT_NE(ErrorOf({{"max_opening", 0.05}}).find("g.json: /max_opening: unknown key"), std::string::npos);
  EXPECT_NE(ErrorOf({{"finger_width_m", "wide"}}).find("g.json: /finger_width_m: must be a number, got a string"),
            std::string::npos);
  EXPECT_NE(ErrorOf(nlohmann::json::array()).find("g.json"), std::string::npos);
  EXPECT_NE(ErrorOf({{"max_opening_m", -1.0}}).find("g.json: /max_opening_m: must be in (0, 0.5], got -1"),
            std::string::npos);
}

}  // namespace
}  // namespace grasp
