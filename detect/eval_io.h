// The JSON of eval.h's report ("grasp-eval/1"): writing it, reading it back checked, and merging the per-fold
// reports of one split from their files.
//   {"format": "grasp-eval/1" ("schema" in older files, also read), "split": null | {"kind": "image", "k": 5, "seed": 0, "fingerprint": "..."},
//    "thresholds": [0.25, 0.3, 0.35],
//    "mean": {"0.25": .., "0.30": .., "0.35": ..}, "std": {"0.25": .. | null, ...},
//    "folds": [{"fold": 0, "n": 16, "missing": 0, "correct": {"0.25": 15, ...}, "accuracy": {"0.25": .., ...}}]}
// Accuracies are fractions in [0, 1]. "fold" is -1 when all images are scored as one set. The standard deviation
// is null when fewer than two folds were scored (it is not determined).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>
#include <grasp/detect/eval.h>

namespace grasp {

nlohmann::json ToJson(const EvalReport& r);
// ToJson written atomically (one-space indent, a final newline).
void SaveEvalReport(const std::filesystem::path& path, const EvalReport& r);
// Unknown keys refused (but a study's "title", "config" and "best_epochs", which its report.json adds); mean, std and
// accuracy are recomputed from the counts (their values are not read). Throws
// InputError naming `where` and the value's pointer ("r.json: /folds/1/correct/0.30: must be an integer in
// [0, 16], got 17").
EvalReport EvalReportFromJson(const nlohmann::json& j, const JsonPlace& where);
EvalReport LoadEvalReport(const std::filesystem::path& path);
// Merges per-fold reports of one split (same split identity and thresholds, no fold twice); throws InputError
// naming the file that does not fit.
EvalReport MergeEvalReports(const std::vector<std::filesystem::path>& paths);

// `grasp eval`'s inputs: a predictions file scored against a dataset, on the test folds of a split file, of a split
// made on the fly, or on every image as one set; or per-fold report files merged instead of scoring.
struct EvalFilesOptions {
  std::string dataset;      // the ground truth's folder (loaded by the caller)
  std::string predictions;  // the predictions file
  std::string split_kind;   // "image" or "object": a split made on the fly; with split_file, checked against its kind
  int folds = 5;            // of the split made on the fly, with seed and val_fraction
  uint64_t seed = 0;
  double val_fraction = 0.2;
  std::string split_file;  // a split file (grasp split) whose test folds are scored
  int fold = -1;           // >= 0: score only this fold
  std::vector<double> thresholds = {0.25, 0.30, 0.35};
  std::vector<std::filesystem::path> merge;  // per-fold reports of one split, merged instead of scoring
  // Throws InputError naming the options: --merge with --dataset or --predictions, or, without --merge, either
  // of those missing.
  void Check() const;
};
// opt.predictions scored against `ds` (opt.dataset's), per fold of opt's split. Throws InputError naming a file
// that cannot be read, or "--split KIND contradicts FILE (a KIND-wise split)".
EvalReport EvaluateFiles(const Dataset& ds, const EvalFilesOptions& opt);
// The same for predictions already read (opt.predictions unused).
EvalReport EvaluatePredictions(const Dataset& ds, const Predictions& p, const EvalFilesOptions& opt);

}  // namespace grasp
