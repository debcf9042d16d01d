// Helpers shared by the `grasp` subcommands (apps/ only: libraries never print).
#pragma once

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "detect/dataset.h"
#include "detect/io_util.h"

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
}  // namespace grasp::app
namespace grasp::refine {
struct RefineOptions;
}
namespace grasp {
struct Predictions;
}
namespace grasp::app {
// Refines every image's list of `p` in place against the dataset's depth (intrinsics from the file, else the
// dataset's intrinsics.json, else nominal Kinect and flagged approximate); overlays when a folder is given.
// Returns (grasps refined, grasps in force closure).
std::pair<size_t, size_t> RefineDataset(const Dataset& ds, const std::string& intrinsics_path,
                                        const refine::RefineOptions& opt, Predictions* p,
                                        const std::string& overlay_dir);
// `grasp bench ...`: benchmarks that print JSON.
void AddBenchRefine(CLI::App& bench, std::vector<Command>& cmds);
void AddBenchRefineDataset(CLI::App& bench, std::vector<Command>& cmds);
void AddBenchDetect(CLI::App& bench, std::vector<Command>& cmds);

// Prints a dataset's warnings (at most `max_shown`, then a count) to stderr.
void PrintWarnings(const std::vector<Warning>& warnings, size_t max_shown = 20);
// Loads a dataset, printing its warnings and a one-line summary to stderr.
Dataset LoadDatasetVerbose(const std::filesystem::path& dir, bool quiet = false);

// Where the project's shipped data lives (data/ in the source tree, or GRASP_DATA_DIR).
std::filesystem::path ShippedDataDir();

}  // namespace grasp::app
