#include <grasp/pipeline/dataset_report.h>

#include <opencv2/core.hpp>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>

namespace grasp::pipeline {

DatasetReport ReportDataset(const Dataset& ds, bool check_images) {
  DatasetReport r;
  for (const Sample& s : ds.samples) {
    SampleReport sr;
    sr.id = s.id;
    sr.object_id = s.object_id;
    sr.positives = s.positives.size();
    sr.negatives = s.negatives.size();
    if (check_images) {
      try {
        const cv::Mat rgb = ReadColor(s.rgb_path);
        if (s.rgb_only) {  // no depth to check; the share of the view that shows no image
          sr.no_image_fraction = cv::countNonZero(NoImageMask(rgb)) / static_cast<double>(rgb.total());
        } else {
          const cv::Mat d = LoadSampleDepth(s);
          if (rgb.size() != d.size())
            throw InputError(s.depth_path.string() + ": depth is " + std::to_string(d.cols) + "x" +
                             std::to_string(d.rows) + " but the colour image is " + std::to_string(rgb.cols) + "x" +
                             std::to_string(rgb.rows));
          sr.valid_depth_fraction = cv::countNonZero(d > 0) / static_cast<double>(d.total());
        }
      } catch (const InputError& e) {
        r.image_errors.push_back(e.what());
      }
    }
    r.samples.push_back(sr);
    ++r.samples_per_object[s.object_id];
  }
  return r;
}

}  // namespace grasp::pipeline
