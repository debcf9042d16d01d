// Stands in for cmd_train.cc and cmd_bench_detect.cc in a build without the network (GRASP_WITH_TORCH=OFF): the
// same subcommands exist (so `grasp --help` lists them and scripts get a clear answer), and each exits 2 saying the
// network was not built; the REM model's detections throw the same message as an InputError.
// With GRASP_HANDOVER (the torch-free `grasp` of a build with the network) the same names are registered for
// `grasp --help`, but apps/main.cc hands these verbs to grasp-net before parsing, so nothing here runs.
#include <iostream>

#include "apps/app_util.h"
#include <grasp/detect/predictions.h>

namespace grasp::app {

namespace {

#ifdef GRASP_HANDOVER
const char* kNotBuilt = "runs in grasp-net (the command with the network), not in grasp";
const char* kSuffix = "";
#else
const char* kNotBuilt = "the detector network was not built (configured with GRASP_WITH_TORCH=OFF)";
const char* kSuffix = " [not built: GRASP_WITH_TORCH=OFF]";
#endif

void AddNotBuilt(CLI::App& parent, std::vector<Command>& cmds, const std::string& name, const std::string& what) {
  CLI::App* sub = parent.add_subcommand(name, what + kSuffix);
  sub->allow_extras();
  cmds.push_back({sub, [name]() {
                    std::cerr << "error: " << name << ": " << kNotBuilt << "\n";
                    return 2;
                  }});
}

}  // namespace

#ifdef GRASP_HANDOVER
bool NetworkBuilt() { return true; }
#else
bool NetworkBuilt() { return false; }
#endif

void AddTrain(CLI::App& app, std::vector<Command>& cmds) { AddNotBuilt(app, cmds, "train", "Train the REM detector"); }
void AddModel(CLI::App& app, std::vector<Command>& cmds) {
  AddNotBuilt(app, cmds, "model", "Describe a model file, or record its training scale");
}
void AddStudy(CLI::App& app, std::vector<Command>& cmds) {
  AddNotBuilt(app, cmds, "study", "k-fold cross validation of the REM detector");
}
void AddStudyReport(CLI::App& app, std::vector<Command>& cmds) {
  AddNotBuilt(app, cmds, "study-report", "One table over several studies");
}
void AddBenchDetect(CLI::App& bench, std::vector<Command>& cmds) {
  AddNotBuilt(bench, cmds, "detect", "Latency of the detector networks");
}

Predictions DetectDatasetWithModel(const std::string& model_path, const Dataset&, double) {
  throw InputError(model_path + ": " + kNotBuilt);
}
ImagePredictions DetectImageWithModel(const std::string& model_path, const std::string&, const cv::Mat&, const cv::Mat&,
                                      double) {
  throw InputError(model_path + ": " + kNotBuilt);
}
std::function<std::vector<GraspRect>(const cv::Mat&, const cv::Mat&)> FrameDetectorWithModel(
    const std::string& model_path, double, double*, int, std::string*) {
  throw InputError(model_path + ": " + kNotBuilt);
}

}  // namespace grasp::app
