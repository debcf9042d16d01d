// Stands in for cmd_train.cc in a build without the network (GRASP_WITH_TORCH=OFF): the
// same subcommands exist (so `grasp --help` lists them and scripts get a clear answer), and each exits 2 saying the
// network was not built; the REM model's detections throw the same message as an InputError.
// With GRASP_HANDOVER (the torch-free `grasp` of a build with the network) the same names are registered for
// `grasp --help`, but apps/main.cc hands these verbs to grasp-net before parsing, so nothing here runs.
#include <map>

#include "apps/app_util.h"
#include <grasp/pipeline/detect_request.h>

namespace grasp::app {

namespace {

#ifdef GRASP_HANDOVER
constexpr bool kBuilt = true;
const char *kNotBuilt = "runs in grasp-net (the command with the network), not in grasp", *kSuffix = "";
#else
constexpr bool kBuilt = false;
const char *kNotBuilt = "the detector network was not built (configured with GRASP_WITH_TORCH=OFF)",
           *kSuffix = " [not built: GRASP_WITH_TORCH=OFF]";
#endif

// "error: WHAT: not built" and exit status 2, as apps/main.cc reports an InputError.
[[noreturn]] void NotBuilt(const std::string& what) { throw InputError(what + ": " + kNotBuilt); }

// The network's verbs (registered by name only) and what --help says of each.
const std::map<std::string, std::string> kVerbs = {{"train", "Train the REM detector"},
                                                   {"model", "Describe a model file, or record its training scale"},
                                                   {"study", "k-fold cross validation of the REM detector"},
                                                   {"study-report", "One table over several studies"},
                                                   {"detect", "Latency of the detector networks"}};

void AddNotBuilt(CLI::App& parent, std::vector<Command>& cmds, const std::string& name) {
  CLI::App* sub = parent.add_subcommand(name, kVerbs.at(name) + kSuffix)->allow_extras();
  cmds.push_back({sub, [name]() -> int { NotBuilt(name); }});
}

}  // namespace

void AddTrain(CLI::App& app, std::vector<Command>& cmds) { AddNotBuilt(app, cmds, "train"); }
void AddModel(CLI::App& app, std::vector<Command>& cmds) { AddNotBuilt(app, cmds, "model"); }
void AddStudy(CLI::App& app, std::vector<Command>& cmds) { AddNotBuilt(app, cmds, "study"); }
void AddStudyReport(CLI::App& app, std::vector<Command>& cmds) { AddNotBuilt(app, cmds, "study-report"); }
void AddBenchDetect(CLI::App& bench, std::vector<Command>& cmds) { AddNotBuilt(bench, cmds, "detect"); }

pipeline::ModelDetectors NetworkDetectors() {
  return {kBuilt, [](const std::string& model, double, double*, int, std::string*) -> pipeline::FrameDetector {
            NotBuilt(model);
          }};
}

}  // namespace grasp::app
