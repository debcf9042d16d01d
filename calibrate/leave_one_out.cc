#include <grasp/calibrate/leave_one_out.h>

#include <algorithm>
#include <cmath>

namespace grasp::calibrate {

LeaveOneOut LeaveOneOutResiduals(const HandEyeProblem& p,
                                 const std::function<std::optional<HandEyeEstimate>(const HandEyeProblem&)>& solve) {
  LeaveOneOut out;
  double sp = 0, sm = 0;
  int n = 0;
  for (int i = 0; i < p.NumViews(); ++i) {
    HandEyeProblem q = p;
    q.view_names.erase(q.view_names.begin() + i);
    q.arm_poses.erase(q.arm_poses.begin() + i);
    q.corners.erase(q.corners.begin() + i);
    const auto e = solve(q);
    LeaveOneOutView v;
    v.view = p.view_names[i];
    if (!e) {
      v.rms_px = v.rms_mm = NAN;
      out.per_view.push_back(v);
      continue;
    }
    const ViewResiduals r = ViewErrors(p, i, *e);
    double vp = 0, vm = 0;
    for (size_t k = 0; k < r.px.size(); ++k) {
      vp += r.px[k] * r.px[k];
      vm += r.mm[k] * r.mm[k];
    }
    sp += vp;
    sm += vm;
    n += static_cast<int>(r.px.size());
    v.rms_px = std::sqrt(vp / std::max<size_t>(1, r.px.size()));
    v.rms_mm = std::sqrt(vm / std::max<size_t>(1, r.px.size()));
    out.per_view.push_back(v);
  }
  out.rms_px = n ? std::sqrt(sp / n) : NAN;
  out.rms_mm = n ? std::sqrt(sm / n) : NAN;
  return out;
}

}  // namespace grasp::calibrate
