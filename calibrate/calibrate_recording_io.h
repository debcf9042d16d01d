// The verification report (`grasp-verification/1`, written by `grasp calibrate verify --json`; its keys are listed
// in calibrate_recording.h): a Verification written to JSON and read back.
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/calibrate/calibrate_recording.h>
#include <grasp/core/json_io.h>

namespace grasp::calibrate {

nlohmann::json ToJson(const Verification& v);
// Accepts the "format" key, the old "schema" key or none.
Verification VerificationFromJson(const nlohmann::json& j, const JsonPlace& where);

}  // namespace grasp::calibrate
