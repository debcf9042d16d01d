// The plan file (`grasp-calibration-plan/1`, written by `grasp calibrate plan --out`; its keys are listed in
// calibration_plan.h): a CalibrationPlan written to JSON and read back.
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/calibrate/calibration_plan.h>
#include <grasp/core/json_io.h>

namespace grasp::calibrate {

nlohmann::json ToJson(const CalibrationPlan& plan);
// Accepts the "format" key, the old "schema" key or none; throws InputError naming `where` and the field.
CalibrationPlan CalibrationPlanFromJson(const nlohmann::json& j, const JsonPlace& where);

}  // namespace grasp::calibrate
