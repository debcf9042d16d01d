// Training the detector: its config file, the loop with checkpoints and resume, validation per epoch, and top-1
// scoring of a model on labelled frames.
//
// Config file ("grasp-train/1", JSON, read and written by trainer_io.h; every key optional, unknown keys rejected;
// files written before "format" carry "schema": "grasp-train/1", also read):
//   {"format": "grasp-train/1",
//    "net": {"width": 0.25, "anchors": 1, "angle_head": "cls", "rem": true, "rotation_activation": true,
//            "rem_channels": 256},
//    "augment": {"crop_px": 360, "input_px": 320, "max_shift_px": 80, "rotate_deg": 180, "scale_min": 0.9,
//                "scale_max": 1.1, "flip": true, "depth_noise": 0.01},
//    "encoding": {"depth_span_m": 0.10},
//    "loss": {"coord": 1, "angle": 1, "confidence": 5, "no_object": 1, "ignore_iou": 0.6, "intermediate": 0.5},
//    "train": {"epochs": 60, "batch": 8, "views_per_sample": 4, "lr": 0.001, "weight_decay": 0.0005,
//              "warmup_epochs": 2, "seed": 0, "threads": 2, "ema": 0},
//    "data": {"synth_count": 0, "synth_seed": 1,
//             "datasets": [{"path": "../shared/data/cornell_supplement", "kind": "cornell_supplement"}]}}
// Optional keys written only when set (so older run folders still resume): "train.init", a model file (relative
// paths from the config file's folder) whose weights start the run, of the same "net" (fine-tuning a pre-trained
// network); "augment.depth_dropout" (see augment.h); "data.datasets", datasets (path relative to the config file's
// folder, kind as LoadDatasetOfKind) whose every sample is added to the training images of every run and fold.
// The learning rate warms up linearly over warmup_epochs, then follows a cosine to zero (Adam with decoupled
// weight decay left to the optimiser's L2 term). One epoch draws views_per_sample random views of each training
// sample. "ema" > 0 keeps an exponential moving average of the weights and BatchNorm statistics (decay per step
// min(ema, (1 + n) / (10 + n)) after n steps, as timm's ModelEma); validation, best.pt and the final model then use
// the average, which moves less between epochs than the raw weights (0: off, the raw weights). "data" names what
// the command adds to the real training images: synth_count synthetic scenes from `grasp synth` with synth_seed
// (the library takes samples; the command makes them).
//
// Run folder: config.json (the config as run), last.pt (checkpoint: model, optimiser, epoch, random state, log),
// best.pt (the model file of the epoch with the best validation accuracy at IoU 0.25, ties to the earlier; the last
// epoch when there is no validation part), log.csv (one row per epoch), val_accuracy.png (the curve).
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/detect/augment.h>
#include <grasp/detect/dataset.h>
#include <grasp/detect/metric.h>
#include <grasp/detect/net/config.h>
#include <grasp/detect/net/detector.h>
#include <grasp/detect/rgbd_encoding.h>

namespace grasp::net {

struct TrainOptions {
  int epochs = 60;
  int batch = 8;
  int views_per_sample = 4;
  double lr = 1e-3;
  double weight_decay = 5e-4;
  int warmup_epochs = 2;
  uint64_t seed = 0;
  int threads = 2;
  double ema = 0;    // decay of the weight average per step; 0 = off
  std::string init;  // model file to start from (as written in the config); empty = random initialisation
};

struct ExtraDataset {
  std::string path;  // as written in the config
  DatasetKind kind = DatasetKind::kAuto;
};

inline constexpr const char* kTrainFormat = "grasp-train/1";

struct TrainConfig {
  GraspNetConfig net;
  AugmentOptions augment;
  RgbdEncodingOptions encoding;
  LossWeights loss;
  TrainOptions train;
  int synth_count = 0;
  uint64_t synth_seed = 1;
  std::vector<ExtraDataset> datasets;
  // data.px_per_m: pixels per metre at the table of the training frames (Cornell's unless the frames come from
  // another camera at another distance), recorded in the model files the run writes for detection at scale.
  double train_px_per_m = kCornellPixelsPerM;
  std::filesystem::path base_dir;  // the config file's folder (relative paths start there); not serialised
  std::filesystem::path Resolve(const std::string& p) const;
  void Check() const;  // throws InputError naming the field
  ModelMeta Meta() const { return {net, augment, encoding, train_px_per_m}; }
};

// One labelled frame, encoded once (CV_8UC3: R, G and the encoded depth times 255), at the original camera frame's
// pixel scale: an RGB-only view (the supplement) is resized by 1 / pixel_scale (224 -> 320 px, so that after the
// crop_px -> input_px scaling of training it reaches the network at the scale whole frames do at inference), its
// depth channel is the no-depth value 0.5 and its views are cut as pre-cut views (ViewSource).
struct TrainSample {
  std::string id;
  ViewSource source;
  cv::Mat encoded;
  std::vector<GraspRect> positives;     // for the loss
  std::vector<LabelledGrasp> labelled;  // for the metric (exact corners)
};
TrainSample EncodeSample(const Sample& s, const RgbdEncodingOptions& enc);
// The samples `ids` of `ds` encoded (InputError naming the dataset for an id it lacks); every sample with no ids.
std::vector<TrainSample> EncodeSamples(const Dataset& ds, const std::vector<std::string>& ids,
                                       const RgbdEncodingOptions& enc);
std::vector<TrainSample> EncodeAll(const Dataset& ds, const RgbdEncodingOptions& enc);
// How far the crop centre of a pre-cut view moves (original-frame pixels): the views were already cut at a random
// shift of up to 50 px (71 px at the frame's scale).
inline constexpr double kPreCutViewShiftPx = 40;

struct EpochLog {
  int epoch = 0;  // 1-based
  double loss = 0, coord = 0, confidence = 0, no_object = 0, angle = 0, intermediate = 0;
  double lr = 0, seconds = 0;
  std::array<double, 3> val_accuracy{-1, -1, -1};  // at IoU 0.25, 0.30, 0.35; -1 without a validation part
};

struct TrainProgress {
  int epoch = 0, epochs = 0, step = 0, steps = 0;
  double loss = 0;  // running mean over the epoch so far
  double images_per_s = 0;
  double eta_s = 0;                    // for the whole run
  const EpochLog* finished = nullptr;  // set once per epoch, after validation
};

struct TrainResult {
  std::vector<EpochLog> log;
  int best_epoch = 0;
  double best_val_accuracy = -1;
  std::filesystem::path best_model;
};

// Data-parallel training over Gloo (libtorch's c10d; docs/studies.md): `world_size` processes, on one machine or
// several, each started with its own `rank`, train one model. Each step's global batch is train.batch images,
// split between the processes in rank order; their gradients are summed (each weighted by its share) so that every
// process takes the same step; BatchNorm's running statistics are averaged every step (its batch statistics are
// each process's own images: the one difference from one process, docs/studies.md bounds it). Rank 0 validates
// and writes the run folder (checkpoints, log, best model); the others write nothing and read its checkpoint to
// resume. A checkpoint of a parallel run resumes in one process and the other way round.
struct ParallelOptions {
  int world_size = 1, rank = 0;
  // Where the processes meet: a file path every process sees (a shared file system; no earlier run's file), or
  // HOST:PORT, rank 0 listening there.
  std::string rendezvous;
  double timeout_s = 1800;  // how long a collective waits for a silent process (a killed one is seen at once)
  // BatchNorm over each process's own images (its running statistics averaged after every step) instead of
  // synchronised over all: two exchanges fewer per BatchNorm layer and step (docs/studies.md: the speed and the
  // difference from one process, measured).
  bool local_batch_norm = false;
  // Throws InputError naming --world-size, --rank or --rendezvous.
  void Check() const;
  // Slurm's SLURM_NTASKS and SLURM_PROCID (an `srun` of N tasks) for world_size and rank when world_size is 1 and
  // the job has several tasks; unchanged otherwise.
  ParallelOptions WithSlurmTasks() const;
};

// Trains into `run_dir`. With `resume` and a last.pt there, continues from it (the config must equal the run's
// config.json, else InputError); without `resume` an existing run folder with a checkpoint is refused. With
// `parallel.world_size` > 1 this process is one rank of a data-parallel run (ParallelOptions); a process it loses
// contact with stops it with std::runtime_error naming the ranks.
TrainResult Train(const TrainConfig& cfg, const std::vector<TrainSample>& train, const std::vector<TrainSample>& val,
                  const std::filesystem::path& run_dir, bool resume,
                  const std::function<void(const TrainProgress&)>& progress = {}, const ParallelOptions& parallel = {});

// Top-1 accuracy on whole frames at each IoU threshold (0.25, 0.30, 0.35), angle within 30 degrees.
std::array<double, 3> TopOneAccuracy(Detector& det, const std::vector<TrainSample>& samples);

// Writes log.csv and val_accuracy.png for a run's log (done by Train after every epoch).
void WriteTrainLog(const std::filesystem::path& run_dir, const std::vector<EpochLog>& log);
// Reads a log.csv back, its columns found by their header names (so a column added later moves nothing); an empty
// cell of a validation column reads as -1. Throws InputError naming the file and the missing column or bad line.
std::vector<EpochLog> ReadTrainLog(const std::filesystem::path& log_csv);

}  // namespace grasp::net
