// The hand-eye benchmark (`grasp bench calibrate`): seeded synthetic Dobot (and 6-DOF) recordings, solved by ours
// and by OpenCV's methods, errors of base_from_camera against the truth.
//
//   {"bench": "calibrate", "trials", "seed", "robot_noise_mm", "robot_noise_deg", "marker": {...},
//    "error_of": "base_from_camera", "seconds",
//    "settings": [{"name": "dof4-n10-px0.3", "poses", "corner_noise_px", "height_given",
//                  "ours": {ErrorSummary..., "ms_per_solve"}, "opencv": {"TSAI": {ErrorSummary...}, ...}}]}
//   ErrorSummary: {"rot_err_deg_median", "rot_err_deg_p90", "trans_err_mm_median", "trans_err_mm_p90", "failures"}
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace grasp::bench {

// The errors of one method over the trials of a setting.
struct ErrorStats {
  std::vector<double> rot_deg, trans_mm;  // of the successful trials
  int failures = 0;
};

// Medians and 90th percentiles (linear interpolation), failures counting as infinitely wrong. A method that failed
// in more than half the trials has no meaningful median: every statistic is then NaN (null in JSON).
struct ErrorSummary {
  double rot_deg_median = NAN, rot_deg_p90 = NAN, trans_mm_median = NAN, trans_mm_p90 = NAN;
  int failures = 0;
};
ErrorSummary Summarise(const ErrorStats& s, int trials);

struct BenchCalibrateOptions {
  int trials = 50;  // per setting
  uint64_t seed = 0;
  bool dof6 = true;  // also the 6-DOF settings (else only the 4-axis ones)
  void Check() const;
};

struct BenchSetting {
  std::string name;  // "dof4-n10-px0.3"
  int poses = 0;
  double corner_noise_px = 0;
  bool height_given = false;
  ErrorSummary ours;
  double ms_per_solve = 0;                     // ours, mean over the trials
  std::map<std::string, ErrorSummary> opencv;  // by OpenCvMethods() name
};

struct BenchCalibrateResult {
  BenchCalibrateOptions options;
  double robot_noise_mm = 0.2, robot_noise_deg = 0.05;
  double seconds = 0;
  std::vector<BenchSetting> settings;
};

// Runs every setting (4-axis, then 6-DOF: 10, 20, 40 poses, 0.3 and 1.0 px of corner noise); `progress`, when
// given, is called with each setting's name once it is done.
BenchCalibrateResult RunBenchCalibrate(const BenchCalibrateOptions& options,
                                       const std::function<void(const std::string&)>& progress = {});

// The JSON above (ToJson) is in bench_calibrate_io.h.

}  // namespace grasp::bench
