// Detection from files, the work of `grasp detect`: the detector chosen from a model file, a method or the shipped
// model (ChooseDetector), then either every sample of a dataset (overlays per sample) or one colour + depth pair
// (with or without a camera file), each frame through the one chain of detect_frame.h. The REM network
// is not linked here: the executable that has it hands its detectors in (ModelDetectors), and what is said on the
// way (the detector, the depth, the scale, the objects) goes to a hook, in the order it happens.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/detect/dataset.h>
#include <grasp/detect/predictions.h>
#include <grasp/pipeline/detect_frame.h>
#include <grasp/pipeline/scaled_detection.h>

namespace grasp::pipeline {

// The REM model's detectors, each loading the model file it is given (the network's side of the command: apps/);
// `built` says whether this executable has the network at all. A function left unset throws InputError when a model
// would be run through it.
struct ModelDetectors {
  bool built = false;
  // The model loaded once as a detector of whole frames: at most `max_candidates` rectangles (the best always, the
  // others scoring at least `threshold`); *px_per_m set to its training scale, *scale_note to where that came from.
  std::function<FrameDetector(const std::string& model, double threshold, double* px_per_m, int max_candidates,
                              std::string* scale_note)>
      frame;
};

// What the verbs built on these functions hand them besides the request: a line said on the way (for stderr,
// without its newline), and how a dataset is read (unset: LoadDataset; the command also prints its warnings).
struct RequestHooks {
  std::function<void(const std::string&)> note;
  std::function<Dataset(const std::filesystem::path&)> load_dataset;
};

struct DetectorChoice {
  std::string model;  // the REM model file to run; empty: the depth-blob baseline
  std::string note;   // which one and why ("detector: the shipped REM model ... (no --model given)")
};

// Which detector: `model` when given, else `method` ("rem", "depth-blob" or empty), else the model at
// `shipped_model` when its file is there and the network is built (or `method` is "rem"), else the baseline. Throws
// InputError for a model with method depth-blob ("--model and --method depth-blob exclude each other") and for
// method rem without a model file.
DetectorChoice ChooseDetector(const std::string& model, const std::string& method,
                              const std::filesystem::path& shipped_model, bool network_built);

// The image id a colour file's name gives: Cornell's "pcd0100" for pcd0100r.png, else the name without extension.
std::string IdFromRgbPath(const std::filesystem::path& rgb);

// `grasp detect`'s request (its options by the same names).
struct DetectRequest {
  std::string method, model;            // as ChooseDetector takes them
  std::filesystem::path shipped_model;  // the shipped REM model file (data/models/rem/model.pt)
  std::string dataset;                  // detect on every sample of this dataset ...
  std::string rgb, depth, id, camera;   // ... or on one colour + depth pair (id: from the colour file's name)
  std::string overlay, overlay_dir;     // overlay PNG (one image), folder of overlays (dataset)
  std::string intrinsics;               // with opening_mm: the baseline's focal length
  double opening_mm = 0;                // the baseline ranks objects wider than this gripper opening last
  double threshold = 0.25;              // the model's confidence from which a grasp is marked a candidate
  // The detector's candidates, the detections kept (0: all), the gripper JSON of the spanning rule (empty: the
  // Dobot Magician's; its width limit needs a camera file) and whether the detector's ranking is kept as it stands.
  int candidates = FrameDetectOptions{}.detector_candidates, keep = FrameDetectOptions{}.keep;
  std::string gripper;
  bool all_detections = false;
  // The depth ranking (depth_ranking.h): on, and its three weights (loose, off-centre, wide; they turn it on).
  bool depth_ranking = false;
  std::string depth_weights;  // "loose,off-centre,wide"; empty: the defaults
  // The frame's resize (FrameDetectOptions::scale, frame_px_per_m; 0: not given) and, without a camera, the
  // pyramid's factors ("0.5,1,2"; empty: the default, FrameDetectOptions::pyramid).
  double scale = 0, px_per_m = 0;
  std::string pyramid;
};

struct DetectResult {
  Predictions predictions;
  std::vector<Warning> warnings;  // the dataset's images the baseline could not use
};

// Runs the request: the detector (ChooseDetector, said through hooks.note), then the dataset or the one image, the
// overlays written atomically. Throws InputError for options that exclude or need each other (the message names
// them, as the command's), and for files that cannot be read.
DetectResult RunDetect(const DetectRequest& request, const ModelDetectors& net, const RequestHooks& hooks = {});

// The request's detector loaded once with the chain's settings (RunDetect's first half): what RunDetect runs every
// frame through, and what the Python module's Detector holds. Throws InputError as RunDetect does for the options.
struct PreparedDetection {
  DetectorChoice choice;  // which detector, and the line that says so
  FrameDetector detect;
  FrameDetectOptions options;
  std::string model_scale;  // the model's training scale in words ("none: the depth-blob baseline")
  bool confidences = true;  // the detector's scores are confidences (the candidate flag); false for the baseline
  double threshold = 0.25;  // the confidence from which a written grasp is marked a candidate
};
// The choice's line goes to `note` before the model is loaded.
PreparedDetection PrepareDetection(const DetectRequest& request, const ModelDetectors& net,
                                   const std::function<void(const std::string&)>& note = {});

// One frame through the prepared chain as the predictions entry `id` (RunDetect's one-frame part): `camera` null
// for a frame without a camera file. What is said on the way (the scale, the objects) goes to `note`.
ImagePredictions DetectOneFrame(const PreparedDetection& prepared, const std::string& id, const cv::Mat& bgr,
                                const cv::Mat& depth_m, const FrameCamera* camera,
                                const std::function<void(const std::string&)>& note = {});

// Every sample of a dataset through the prepared chain (DetectDataset).
Predictions DetectDatasetPrepared(const PreparedDetection& prepared, const Dataset& ds,
                                  std::vector<Warning>* warnings = nullptr, std::string* note = nullptr);

// A colour + depth pair read as `grasp detect` reads it: through the camera file when one is named (LoadFrame: the
// depth in its units, both undistorted, sizes checked; `depth_note` says how the depth was read), else the colour
// image and the depth by their types' defaults (sizes checked). Throws InputError naming the file.
struct DetectionFrame {
  cv::Mat bgr, depth_m;
  std::optional<CameraFile> camera;
  std::string depth_note;
  std::optional<FrameCamera> Camera() const;  // the camera as DetectFrame takes it
};
DetectionFrame ReadDetectionFrame(const std::string& rgb, const std::string& depth, const std::string& camera,
                                  const std::string& id);

// `grasp bench real`'s detector of frames: for method "rem" the REM model `model` (empty: `shipped_model`) through
// net.frame, asked for up to `candidates` rectangles scoring at least `threshold`, its training scale and where it
// came from written to *px_per_m and *scale_note; for any other method the depth-blob baseline (both left as they
// are).
FrameDetector FrameDetectorFor(const std::string& method, const std::string& model,
                               const std::filesystem::path& shipped_model, const ModelDetectors& net, double threshold,
                               int candidates, double* px_per_m, std::string* scale_note);

}  // namespace grasp::pipeline
