#include <grasp/calibrate/recording.h>

#include <grasp/calibrate/calibrate_recording.h>  // LoadRecordingWithCorners: defined here, with the reading

#include <grasp/calibrate/recording_io.h>
#include <grasp/core/io_util.h>

#include <opencv2/imgcodecs.hpp>

namespace grasp::calibrate {

std::filesystem::path Recording::Resolve(const std::string& p) const {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : folder / path;
}

// (Here rather than in calibrate_recording.cc, so that a reader of recordings, e.g. the fuzz target, links without
// the solvers.)
Recording LoadRecordingWithCorners(const std::filesystem::path& path, std::vector<std::string>* not_found) {
  Recording r = LoadRecording(path);
  const auto failed = DetectCorners(&r);
  if (not_found) *not_found = failed;
  return r;
}

std::vector<std::string> DetectCorners(Recording* r) {
  std::vector<std::string> failed;
  for (auto& v : r->views) {
    if (v.corners) continue;
    const std::filesystem::path p = r->Resolve(v.image);
    const cv::Mat img = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) throw InputError(p.string() + ": cannot read the image of view " + v.name);
    v.corners = DetectMarker(img, r->marker, r->camera);
    if (v.corners->size() < 4) failed.push_back(v.name);
  }
  return failed;
}

}  // namespace grasp::calibrate
