// The JSON of `grasp bench calibrate` (bench_calibrate_io.h): every setting's errors, ours and OpenCV's.
#include <grasp/bench/bench_calibrate_io.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include <grasp/calibrate/markers_io.h>
#include <grasp/sim/synth_recording.h>

namespace grasp::bench {
using namespace sim;
using namespace calibrate;

namespace {

nlohmann::json NullIfNan(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

nlohmann::json ToJson(const ErrorSummary& s) {
  return {{"rot_err_deg_median", NullIfNan(s.rot_deg_median)},
          {"rot_err_deg_p90", NullIfNan(s.rot_deg_p90)},
          {"trans_err_mm_median", NullIfNan(s.trans_mm_median)},
          {"trans_err_mm_p90", NullIfNan(s.trans_mm_p90)},
          {"failures", s.failures}};
}

nlohmann::json ToJson(const BenchCalibrateResult& r) {
  nlohmann::json settings = nlohmann::json::array();
  for (const auto& s : r.settings) {
    nlohmann::json cvj = nlohmann::json::object();
    for (const auto& [m, e] : s.opencv) cvj[m] = ToJson(e);
    nlohmann::json oj = ToJson(s.ours);
    oj["ms_per_solve"] = s.ms_per_solve;
    settings.push_back({{"name", s.name},
                        {"poses", s.poses},
                        {"corner_noise_px", s.corner_noise_px},
                        {"height_given", s.height_given},
                        {"ours", oj},
                        {"opencv", cvj}});
  }
  return {{"bench", "calibrate"},
          {"trials", r.options.trials},
          {"seed", r.options.seed},
          {"robot_noise_mm", r.robot_noise_mm},
          {"robot_noise_deg", r.robot_noise_deg},
          {"marker", ToJson(SynthRecordingOptions::DefaultMarker())},
          {"error_of", "base_from_camera"},
          {"seconds", r.seconds},
          {"settings", settings}};
}

}  // namespace grasp::bench
