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

namespace grasp::pipeline {
struct ModelDetectors;
}  // namespace grasp::pipeline

namespace grasp::app {

// Each subcommand registers itself on the app and sets `run` to what it does when chosen.
struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

// The verbs, each registering its subcommand on `app` (the `bench` subcommand for AddBench*; AddCalibrateSession
// after AddCalibrate, whose subcommand it joins), in apps/cmd_*.cc.
using AddVerb = void(CLI::App& app, std::vector<Command>& cmds);
AddVerb AddSynth, AddDataset, AddSplit, AddGroundTruth, AddEval, AddDraw, AddDetect, AddDemo, AddRefine, AddTrain,
    AddModel, AddStudy, AddStudyReport, AddPlan, AddCalibrate, AddSynthRecording, AddSimArm, AddExecute,
    AddCalibrateSession, AddFrames;
AddVerb AddBenchRefine, AddBenchRefineDataset, AddBenchDetect, AddBenchReal, AddBenchCalibrate;

// The REM model's detectors of this executable (cmd_train.cc), or, in one without the network (cmd_net_off.cc),
// functions that throw InputError saying it was not built (`built` false; true in the `grasp` that hands over).
pipeline::ModelDetectors NetworkDetectors();

// Prints a dataset's warnings (at most `max_shown`, then a count) to stderr.
void PrintWarnings(const std::vector<Warning>& warnings, size_t max_shown = 20);
// Loads a dataset, printing its warnings and a one-line summary to stderr.
Dataset LoadDatasetVerbose(const std::filesystem::path& dir, bool quiet = false);

// Numeric options. Every one is declared through one of these, which check each value (each entry of a list) as
// it is parsed: text that is not a number, NaN or an infinity (CLI11 reads "nan" and "inf" as doubles), a fraction
// or an exponent for an integer option, or a value outside the range the option documents ends the command with
// exit status 2 and a message naming the option ("--lift-mm: must be zero or positive, got -1"). The range's
// default is any value of magnitude at most 1e9: a larger one is a slip on every option.
CLI::Option* RealOption(CLI::Option* o, const NumberRange& r = NumberRange::Any());
CLI::Option* IntOption(CLI::Option* o, const NumberRange& r = NumberRange::Any());
// A seed: any integer in [0, 2^64) (0 included, a seed like any other).
CLI::Option* SeedOption(CLI::Option* o);

// Where the project's shipped data lives: GRASP_DATA_DIR, else PREFIX/share/grasp/data beside an installed
// PREFIX/bin/grasp, else data/ in the source tree.
std::filesystem::path ShippedDataDir();

}  // namespace grasp::app
