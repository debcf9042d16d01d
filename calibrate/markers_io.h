// The JSON of a calibration target (markers.h), as recordings, `--marker` options and benchmark reports hold it:
//   {"kind": "charuco" | "chessboard" | "circles_symmetric" | "circles_asymmetric" | "aruco" | "apriltag",
//    "cols", "rows", "square_m", "marker_m" (ChArUco), "dictionary" (ChArUco, ArUco, AprilTag),
//    "marker_id" (ArUco, AprilTag)}
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/calibrate/markers.h>
#include <grasp/core/json_io.h>

namespace grasp::calibrate {

nlohmann::json ToJson(const MarkerSpec& m);
// Unknown keys refused; kind required, the others optional (MarkerSpec's defaults, markers.h): cols and rows 2..1000, square_m and
// marker_m positive metres (at most 10; ChArUco: marker_m < square_m), marker_id -1 (the first found) or an id, a
// dictionary OpenCV predefines. Errors name the value's pointer ("rec.json: /marker/square_m: must be ...").
MarkerSpec MarkerSpecFromJson(const JsonIn& j);
MarkerSpec MarkerSpecFromJson(const nlohmann::json& j, const JsonPlace& where);
// The same from JSON text given elsewhere (a `--marker '{"kind": ...}'` option): errors name `source` ("--marker").
MarkerSpec MarkerSpecFromText(const std::string& text, const std::string& source);

}  // namespace grasp::calibrate
