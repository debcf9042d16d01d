// The module's parts, each binding one area of the libraries (python/src/bind_*.cc), and the network's detectors of
// this build (network.cc with the REM network, network_off.cc without).
#pragma once

#include <pybind11/pybind11.h>

#include <grasp/pipeline/detect_request.h>
#include <grasp/refine/refiner.h>

namespace grasp::python {

void BindCore(pybind11::module_& m);       // Camera, Gripper, read_color/read_depth, Frame, load_frame
void BindDetect(pybind11::module_& m);     // Grasp, ImagePredictions, Predictions, Detector, detect, the metric
void BindRefine(pybind11::module_& m);     // Refiner, refine
void BindCalibrate(pybind11::module_& m);  // Calibration, calibrate, plan, Targets
void BindData(pybind11::module_& m);       // Dataset, Sample, evaluate, synth, synth_scene

// What grasp.Detector and grasp.Refiner hold: the detection chain prepared once (the model loaded), the refiner's
// options read once.
struct PyDetector {
  pipeline::PreparedDetection prepared;
};
struct PyRefiner {
  refine::RefineOptions options;
};

// The REM model's detectors of this build (pipeline::ModelDetectors): net::FrameDetectorFromModel, or functions
// that throw NotBuiltError.
pipeline::ModelDetectors NetworkDetectors();
bool NetworkBuilt();

}  // namespace grasp::python
