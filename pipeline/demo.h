// The main job (`grasp demo`) as one call: scenes generated as the calibrated camera over the arm sees them (or a
// dataset), detection, refinement against the depth (force-closure grasps first), joint targets for the arm
// through the calibration, the rectangle metric before and after refinement, and overlays; every file written
// atomically below `out`. The verb reports the steps as they finish (DemoHooks) and adds the simulated execution.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <grasp/detect/dataset.h>
#include <grasp/detect/predictions.h>

namespace grasp::pipeline {

struct DemoOptions {
  std::filesystem::path out = "grasp_demo";
  std::filesystem::path dataset;  // empty: scenes generated into out/scenes
  int count = 6;                  // scenes generated
  uint64_t seed = 0;
  // The eye-to-hand calibration of the camera over the Dobot: generated scenes are what it sees, and the grasps are
  // planned through it. Empty: no plan (a dataset from another camera).
  std::filesystem::path calibration;
  double table_z_mm = -50;  // generated scenes' table in the arm's base frame
  bool anywhere = false;  // generated scenes: objects anywhere in view and of any size, not only where the arm reaches
  // The detector over a whole dataset (the REM model's, from an executable that links the network) and what it is
  // called in the report; unset: the depth-blob baseline.
  std::function<Predictions(const Dataset&)> detect;
  std::string detector = "depth-blob baseline";
  void Check() const;  // InputError naming the option
};

struct DemoHooks {
  std::function<void(const std::string&)> step;                       // a finished step's lines, for people (stdout)
  std::function<void(const std::string&)> warning;                    // a warning or note (stderr)
  std::function<void(const std::filesystem::path& targets)> planned;  // after targets.json is written
};

struct DemoResult {
  std::filesystem::path predictions, refined, targets;  // targets empty when not planned
  int images = 0, grasps_refined = 0, force_closure = 0;
};

DemoResult RunDemo(const DemoOptions& opt, const DemoHooks& hooks = {});

struct ModelDetectors;  // detect_request.h
// The demo's choices from the shipped data: generated scenes are seen from `shipped_calibration`'s camera when no
// calibration is given (a dataset, from another camera, is planned only with a calibration given for it); the
// detector is the REM model `model` (empty: `shipped_model`) through net.frame and DetectDataset (detect_frame.h:
// `grasp detect --dataset`'s chain and defaults, candidates from 0.25), when its file is
// there and the network is built or a model was given, else the depth-blob baseline, said in DemoOptions::detector.
void ChooseDemoDefaults(DemoOptions* demo, const std::string& model, const std::filesystem::path& shipped_calibration,
                        const std::filesystem::path& shipped_model, const ModelDetectors& net);

}  // namespace grasp::pipeline
