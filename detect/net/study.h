// What `grasp train` and `grasp study` do around Train (trainer.h): the training images a config adds, a seeded
// hold-out for model selection, and the k-fold study (a split, one training run per fold with its model chosen on
// the fold's validation part, the test part's predictions, and a report over every fold).
//
// Study folder: split.json (grasp-split/1; a later run must find the same split), fold_<i>/ (a run folder, see
// trainer.h, plus test_predictions.json), and once every fold is in: report.json (the grasp-eval/1 report with
// "title", "config" and "best_epochs" added), report.md (the table) and val_accuracy.png (validation curves).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <grasp/core/plot.h>
#include <grasp/detect/dataset.h>
#include <grasp/detect/eval.h>
#include <grasp/detect/net/detector.h>
#include <grasp/detect/net/trainer.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/split.h>

namespace grasp::net {

// Where a config's synthetic scenes are kept under `dir` (synth_<count>_seed<seed>); the caller writes them there
// (grasp::sim is above this library) when the folder holds no scene.json yet.
std::filesystem::path SynthDatasetDir(const TrainConfig& cfg, const std::filesystem::path& dir);

// One dataset whose samples were added to the training images, for the caller to report.
struct AddedDataset {
  std::filesystem::path dir;
  std::string format;  // the layout found (Dataset::format)
  size_t images = 0;
  double encode_seconds = 0;
  std::vector<Warning> warnings;
};
struct AddedSamples {
  std::vector<TrainSample> samples;
  std::vector<AddedDataset> datasets;  // the config's data.datasets, in order
};
// What every run of a config trains on besides its real images: the synthetic scenes in `synth_dir` (read when
// cfg.synth_count > 0) followed by every sample of the config's data.datasets.
AddedSamples LoadAddedSamples(const TrainConfig& cfg, const std::filesystem::path& synth_dir);

// A seeded hold-out of `fraction` of a dataset's samples for model selection: whole images, or whole objects (by
// object id; InputError naming the sample without one). The validation ids come sorted, the training ids in the
// permutation's order (as `grasp train` always drew them).
struct HoldOut {
  std::vector<std::string> train, val;
};
HoldOut HoldOutForValidation(const Dataset& ds, double fraction, uint64_t seed, bool by_object);

// The images `grasp train` trains and selects on. With `split_file` (grasp split; exactly one dataset, checked
// against it): fold `fold`'s train and val parts. Without: every dataset's samples train, but for a seeded hold-out
// of `val_fraction` of the first's (images, or whole objects with val_by_object) for model selection.
struct TrainingSetOptions {
  std::filesystem::path split_file;
  int fold = -1;
  double val_fraction = 0.2;
  uint64_t val_seed = 0;
  bool val_by_object = false;
};
struct TrainingSet {
  std::vector<TrainSample> train, val;
  std::vector<std::string> val_ids;  // the hold-out's ids, sorted (empty with a split file)
};
// Throws InputError naming the option (--split, --fold) or the file.
TrainingSet AssembleTrainingSet(const TrainConfig& cfg, const std::vector<Dataset>& datasets,
                                const TrainingSetOptions& opt);

// A detection as a predictions entry: every rectangle, ranked, marked "candidate" when its score reaches threshold.
ImagePredictions ToImagePredictions(const std::string& id, const Detection& d, double threshold);

// What a study run reports to its caller (the library prints nothing).
// A whole-frame detector: colour and depth (metres) in, ranked rectangles out.
using FrameFn = std::function<std::vector<GraspRect>(const cv::Mat& bgr, const cv::Mat& depth_m)>;
// How a fold's test frames are detected: `detect` is the fold's chosen model, asked for up to `candidates`
// rectangles after NMS whatever their score; the result holds one entry per id of `ids` (samples of `ds`), in order.
struct TestDetection {
  int candidates = 100;
  std::function<Predictions(const FrameFn& detect, const Dataset& ds, const std::vector<std::string>& ids)> predict;
};

struct StudyHooks {
  std::function<void(const std::string& line)> note;             // one line of news (a fold skipped, sizes)
  std::function<void(int fold, const TrainProgress&)> progress;  // Train's progress, per fold
  // The test frames' detection (the executable's one chain, pipeline/detect_frame.h); unset: the model's own
  // ranking, candidates from a confidence of 0.25.
  TestDetection test;
};

struct StudyOptions {
  SplitOptions split;
  int only_fold = -1;   // >= 0: run only this fold
  bool resume = false;  // continue folds from their checkpoints (and rerun finished folds' test predictions)
  std::string title;    // of the report; empty: StudyTitle
};

struct StudyReport {
  std::string title;
  EvalReport eval;
  std::vector<int> best_epochs;  // per fold, the first epoch with the best validation accuracy
  std::string markdown;
  std::filesystem::path markdown_path;
};

// "cls + REM, 1 anchor(s), width 0.25, image-wise".
std::string StudyTitle(const TrainConfig& cfg, SplitKind kind);

// The validation accuracy at IoU 0.25 per epoch, in percent, of a run's log.csv (epochs without one left out).
PlotSeries ValidationCurve(const std::filesystem::path& log_csv, const std::string& label);

// The Markdown table of one study.
std::string StudyMarkdown(const std::string& title, const EvalReport& r, const std::vector<int>& best_epochs);

// The study folder's split: MakeSplit's, written to out/split.json when the folder has none; InputError when the
// folder holds a different one (other kind, k, seed or data). With `must_exist`, a folder without split.json is an
// InputError too (not a study folder).
Split StudySplit(const Dataset& ds, const SplitOptions& opt, const std::filesystem::path& out, bool must_exist = false);

// The report of a study folder from its folds' test predictions, only when every fold has them (report.json,
// report.md, val_accuracy.png written); otherwise `missing` says, fold by fold, which are not in and why (never
// started, or started without test predictions: failed, killed or still running), and no report is written.
// The folder's split must be the one `opt.split` makes of `ds` (StudySplit).
struct StudyMerge {
  std::optional<StudyReport> report;
  std::vector<int> missing_folds;
  std::vector<std::string> missing;  // "fold 1: not started (no .../fold_1)", one line per missing fold
};
StudyMerge MergeStudy(const TrainConfig& cfg, const Dataset& ds, const std::filesystem::path& out,
                      const StudyOptions& opt);

// The whole study into `out`: the split (StudySplit), each fold not done yet (or every one with resume), then the
// report (MergeStudy) when every fold has its test predictions; nullopt while some fold is missing (`missing_fold`
// says the first).
std::optional<StudyReport> RunStudy(const TrainConfig& cfg, const Dataset& ds, const AddedSamples& added,
                                    const std::filesystem::path& out, const StudyOptions& opt,
                                    const StudyHooks& hooks = {}, int* missing_fold = nullptr);

// One table over several studies (their report.json) and their mean validation curves over the folds (folds
// without a log.csv are left out of the curve, with a note).
struct StudySummary {
  std::string markdown;
  std::vector<PlotSeries> curves;
  std::vector<std::string> notes;
};
StudySummary SummarizeStudies(const std::vector<std::filesystem::path>& studies);

}  // namespace grasp::net
