// OpenCV's hand-eye methods as references, behind the same problem and estimate types as ours.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <grasp/calibrate/hand_eye_problem.h>

namespace grasp::calibrate {

// calib3d's calibrateHandEye: TSAI, PARK, HORAUD, ANDREFF, DANIILIDIS; calibrateRobotWorldHandEye: SHAH, LI.
enum class OpenCvMethod { kTsai, kPark, kHoraud, kAndreff, kDaniilidis, kShah, kLi };
std::string ToString(OpenCvMethod m);                       // "TSAI", ... as OpenCV names them
OpenCvMethod OpenCvMethodFromString(const std::string& s);  // throws InputError naming an unknown method
// Every method's name, in the order above (the benchmark's JSON keys).
std::vector<std::string> OpenCvMethods();

// One of OpenCvMethods(), fed the per-view PnP poses (CameraFromMarkerPnP). For calibrateHandEye, M is the average
// of inverse(B_i) C camera_from_marker_i over the views. Returns nullopt when the method gives no finite answer or
// fewer than 3 views have a marker pose. The string form throws InputError naming `method` when it is not one of
// OpenCvMethods().
std::optional<HandEyeEstimate> SolveOpenCv(const HandEyeProblem& p, OpenCvMethod method,
                                           const std::vector<std::optional<Eigen::Isometry3d>>& camera_from_marker);
std::optional<HandEyeEstimate> SolveOpenCv(const HandEyeProblem& p, const std::string& method,
                                           const std::vector<std::optional<Eigen::Isometry3d>>& camera_from_marker);

}  // namespace grasp::calibrate
