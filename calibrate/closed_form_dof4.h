// Closed-form hand-eye start for a 4-axis arm (every B_i a rotation about the base's vertical only).
#pragma once

#include <optional>
#include <vector>

#include <grasp/calibrate/hand_eye_problem.h>

namespace grasp::calibrate {

// Translation equations only (no per-view PnP rotation is trusted for the camera's rotation). M's height along the
// vertical is set from the facts, else 0 (it is not observable). When the motions are too poor for the linear
// solve (rank-deficient), the Kabsch start (closed_form_kabsch.h) is returned instead. `method`, when given, says
// which of the two gave the answer (kDof4Linear | kDof4Kabsch). Returns nullopt with fewer than 4 views with a
// marker pose or when the answer is not finite.
std::optional<HandEyeEstimate> ClosedFormDof4(const HandEyeProblem& p,
                                              const std::vector<std::optional<Eigen::Isometry3d>>& camera_from_marker,
                                              ClosedForm* method = nullptr);

}  // namespace grasp::calibrate
