// Leave-one-out residuals: how well a solve without a view predicts that view's corners.
#pragma once

#include <functional>
#include <optional>

#include <grasp/calibrate/hand_eye_problem.h>

namespace grasp::calibrate {

// Leave-one-out with any solver: for each view, `solve` is given the problem without it, and the view's corners are
// predicted from the result. Views whose solve fails are left out (and named in per_view with NaN).
LeaveOneOut LeaveOneOutResiduals(const HandEyeProblem& p,
                                 const std::function<std::optional<HandEyeEstimate>(const HandEyeProblem&)>& solve);

}  // namespace grasp::calibrate
