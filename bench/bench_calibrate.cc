#include <grasp/bench/bench_calibrate.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include <grasp/calibrate/hand_eye.h>
#include <grasp/sim/synth_recording.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>

namespace grasp::bench {
using namespace sim;
using namespace calibrate;

ErrorSummary Summarise(const ErrorStats& s, int trials) {
  ErrorSummary out;
  out.failures = s.failures;
  if (static_cast<int>(s.rot_deg.size()) * 2 < trials) return out;
  std::vector<double> r = s.rot_deg, t = s.trans_mm;
  for (int i = 0; i < s.failures; ++i) r.push_back(INFINITY), t.push_back(INFINITY);
  out.rot_deg_median = Quantile(r, 0.5);
  out.rot_deg_p90 = Quantile(r, 0.9);
  out.trans_mm_median = Quantile(t, 0.5);
  out.trans_mm_p90 = Quantile(t, 0.9);
  return out;
}

void BenchCalibrateOptions::Check() const {
  if (trials < 1) throw InputError("bench calibrate: trials must be at least 1");
}

BenchCalibrateResult RunBenchCalibrate(const BenchCalibrateOptions& options,
                                       const std::function<void(const std::string&)>& progress) {
  options.Check();
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  BenchCalibrateResult out;
  out.options = options;
  const std::vector<std::string> methods = OpenCvMethods();
  std::vector<bool> dof6s = {false};
  if (options.dof6) dof6s.push_back(true);
  for (bool dof6 : dof6s)
    for (int n : {10, 20, 40})
      for (double px : {0.3, 1.0}) {
        ErrorStats ours;
        std::map<std::string, ErrorStats> cv_stats;
        double ms_ours = 0;
        for (int t = 0; t < options.trials; ++t) {
          SynthRecordingOptions so;
          so.motion = dof6 ? SynthMotion::kSixDof : SynthMotion::kDobot;
          so.num_poses = n;
          so.corner_noise_px = px;
          so.robot_noise_mm = out.robot_noise_mm;
          so.robot_noise_deg = out.robot_noise_deg;
          // 4-axis: every method gets the marker's height; 6-DOF needs none, so none gets it.
          so.give_marker_height = !dof6;
          so.seed = options.seed * 1000003 + t * 7 + (dof6 ? 500000 : 0) + n * 31 + (px > 0.5 ? 1 : 0);
          const SynthRecording s = MakeSynthRecording(so);
          const HandEyeProblem p = ProblemFromRecording(s.recording);
          HandEyeOptions ho;
          ho.corner_sigma_px = px;
          ho.compute_covariance = false;
          const auto t1 = clock::now();
          const HandEyeReport rep = SolveHandEye(p, ho);
          ms_ours += std::chrono::duration<double, std::milli>(clock::now() - t1).count();
          if (rep.success) {
            ours.rot_deg.push_back(RotationErrorDeg(rep.estimate.camera_pose, s.base_from_camera));
            ours.trans_mm.push_back(TranslationErrorMm(rep.estimate.camera_pose, s.base_from_camera));
          } else {
            ++ours.failures;
          }
          const auto cm = CameraFromMarkerPnP(p);
          for (const auto& m : methods) {
            auto e = SolveOpenCv(p, m, cm);
            ErrorStats& st = cv_stats[m];
            if (!e) {
              ++st.failures;
              continue;
            }
            const HandEyeEstimate f = ApplyHeightFact(p, *e);
            const double re = RotationErrorDeg(f.camera_pose, s.base_from_camera);
            const double te = TranslationErrorMm(f.camera_pose, s.base_from_camera);
            if (!std::isfinite(re) || !std::isfinite(te)) {
              ++st.failures;
              continue;
            }
            st.rot_deg.push_back(re);
            st.trans_mm.push_back(te);
          }
        }
        char name[64];
        std::snprintf(name, sizeof(name), "%s-n%d-px%.1f", dof6 ? "dof6" : "dof4", n, px);
        BenchSetting setting;
        setting.name = name;
        setting.poses = n;
        setting.corner_noise_px = px;
        setting.height_given = !dof6;
        setting.ours = Summarise(ours, options.trials);
        setting.ms_per_solve = ms_ours / options.trials;
        for (const auto& m : methods) setting.opencv[m] = Summarise(cv_stats[m], options.trials);
        out.settings.push_back(setting);
        if (progress) progress(setting.name);
      }
  out.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return out;
}

}  // namespace grasp::bench
