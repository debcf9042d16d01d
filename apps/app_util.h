// Helpers shared by the `grasp` subcommands (apps/ only: libraries never print).
#pragma once

#include <filesystem>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>

#include <grasp/detect/dataset.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::app {

// Each subcommand registers itself on the app and sets `run` to what it does when chosen.
struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

void AddSynth(CLI::App& app, std::vector<Command>& cmds);
void AddDataset(CLI::App& app, std::vector<Command>& cmds);
void AddSplit(CLI::App& app, std::vector<Command>& cmds);
void AddGroundTruth(CLI::App& app, std::vector<Command>& cmds);
void AddEval(CLI::App& app, std::vector<Command>& cmds);
void AddDraw(CLI::App& app, std::vector<Command>& cmds);
void AddDetect(CLI::App& app, std::vector<Command>& cmds);
void AddDemo(CLI::App& app, std::vector<Command>& cmds);
void AddRefine(CLI::App& app, std::vector<Command>& cmds);
void AddTrain(CLI::App& app, std::vector<Command>& cmds);
void AddModel(CLI::App& app, std::vector<Command>& cmds);
void AddStudy(CLI::App& app, std::vector<Command>& cmds);
void AddStudyReport(CLI::App& app, std::vector<Command>& cmds);
}  // namespace grasp::app
namespace grasp {
struct Predictions;
struct ImagePredictions;
}  // namespace grasp
namespace grasp::app {
// `grasp bench ...`: benchmarks that print JSON.
void AddBenchRefine(CLI::App& bench, std::vector<Command>& cmds);
void AddBenchRefineDataset(CLI::App& bench, std::vector<Command>& cmds);
void AddBenchDetect(CLI::App& bench, std::vector<Command>& cmds);
void AddBenchReal(CLI::App& bench, std::vector<Command>& cmds);
// `grasp calibrate [verify|plan|import]`, `grasp synth-recording`, `grasp bench calibrate` (apps/cmd_calibrate.cc).
void AddCalibrate(CLI::App& app, std::vector<Command>& cmds);
void AddSynthRecording(CLI::App& app, std::vector<Command>& cmds);
void AddBenchCalibrate(CLI::App& bench, std::vector<Command>& cmds);
void AddSimArm(CLI::App& app, std::vector<Command>& cmds);
void AddExecute(CLI::App& app, std::vector<Command>& cmds);
void AddCalibrateSession(CLI::App& app, std::vector<Command>& cmds);  // after AddCalibrate
void AddFrames(CLI::App& app, std::vector<Command>& cmds);

// Whether this build has the detector network (GRASP_WITH_TORCH); without it the network's commands exit 2 and the
// two functions below throw InputError saying so (apps/cmd_net_off.cc).
bool NetworkBuilt();
// The REM model's detections (cmd_train.cc): whole frames, ranked after NMS, the best always present, each grasp
// marked "candidate" when its confidence reaches `threshold`.
Predictions DetectDatasetWithModel(const std::string& model_path, const Dataset& ds, double threshold);
ImagePredictions DetectImageWithModel(const std::string& model_path, const std::string& id, const cv::Mat& bgr,
                                      const cv::Mat& depth_m, double threshold);
// The model loaded once, as a whole-frame detector of ranked rectangles; `px_per_m` is set to the pixel scale the
// model was trained at (pixels per metre at the table: recorded in the model file, else Cornell's), and `scale_note`
// to where it came from ("487 px/m, recorded in the model file"). At most `max_candidates` rectangles (after NMS),
// the best always, the others when they score at least `threshold`.
std::function<std::vector<GraspRect>(const cv::Mat&, const cv::Mat&)> FrameDetectorWithModel(
    const std::string& model_path, double threshold, double* px_per_m, int max_candidates = 20,
    std::string* scale_note = nullptr);

// This process's peak resident memory (VmHWM in /proc/self/status), in kB; 0 where it cannot be read.
long PeakResidentKb();

// Prints a dataset's warnings (at most `max_shown`, then a count) to stderr.
void PrintWarnings(const std::vector<Warning>& warnings, size_t max_shown = 20);
// Loads a dataset, printing its warnings and a one-line summary to stderr.
Dataset LoadDatasetVerbose(const std::filesystem::path& dir, bool quiet = false);

void AddPlan(CLI::App& app, std::vector<Command>& cmds);

// Numeric options. Every one is declared through one of these, which check each value (each entry of a list) as
// it is parsed: text that is not a number, NaN or an infinity (CLI11 reads "nan" and "inf" as doubles), a fraction
// or an exponent for an integer option, or a value outside the range the option documents ends the command with
// exit status 2 and a message naming the option ("--lift-mm: must be zero or positive, got -1"). The range's
// default is any value of magnitude at most 1e9: a larger one is a slip on every option.
CLI::Option* RealOption(CLI::Option* o, const NumberRange& r = NumberRange::Any());
CLI::Option* IntOption(CLI::Option* o, const NumberRange& r = NumberRange::Any());
// A seed: any integer in [0, 2^64) (0 included, a seed like any other).
CLI::Option* SeedOption(CLI::Option* o);

// Where the project's shipped data lives (data/ in the source tree, or GRASP_DATA_DIR).
std::filesystem::path ShippedDataDir();

}  // namespace grasp::app
