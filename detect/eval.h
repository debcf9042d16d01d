// Top-1 scoring of predictions under the Cornell rectangle metric, per fold of a split, with the paper's summary:
// the mean of the per-fold accuracies and their sample standard deviation.
//
// JSON report ("grasp-eval/1"):
//   {"format": "grasp-eval/1" ("schema" in older files, also read), "split": null | {"kind": "image", "k": 5, "seed": 0, "fingerprint": "..."},
//    "thresholds": [0.25, 0.3, 0.35],
//    "mean": {"0.25": .., "0.30": .., "0.35": ..}, "std": {"0.25": .. | null, ...},
//    "folds": [{"fold": 0, "n": 16, "missing": 0, "correct": {"0.25": 15, ...}, "accuracy": {"0.25": .., ...}}]}
// Accuracies are fractions in [0, 1]. "fold" is -1 when all images are scored as one set. The standard deviation
// is null when fewer than two folds were scored (it is not determined).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include <grasp/core/math.h>
#include <grasp/detect/dataset.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/split.h>

namespace grasp {

struct FoldScore {
  int fold = -1;             // -1: all images as one set
  int n = 0;                 // labelled images scored
  int missing = 0;           // of which had no prediction (counted as misses)
  std::vector<int> correct;  // per threshold
  double Accuracy(size_t t) const { return n > 0 ? static_cast<double>(correct[t]) / n : 0.0; }
};

struct SplitIdentity {
  std::string kind;
  int k = 0;
  uint64_t seed = 0;
  std::string fingerprint;  // hash of the folds' test lists
};

struct EvalReport {
  std::vector<double> thresholds;
  std::optional<SplitIdentity> split;
  std::vector<FoldScore> folds;
  std::vector<double> mean;                // per threshold
  std::vector<std::optional<double>> std;  // per threshold; empty optional when not determined
  std::vector<Warning> warnings;           // e.g. predictions for images the dataset does not hold
  void Summarize();                        // recomputes mean and std from folds
};

struct EvalOptions {
  std::vector<double> thresholds = {0.25, 0.30, 0.35};
  const Split* split = nullptr;  // null: all images as one set
  std::optional<int> only_fold;  // score just this fold of the split
  double max_angle_diff_rad = 30.0 * kPi / 180.0;
};

EvalReport Evaluate(const Dataset& ds, const Predictions& pred, const EvalOptions& opt);
SplitIdentity IdentityOf(const Split& s);

std::string ThresholdKey(double t);  // "0.25"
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
// A plain-text table: one row per fold, then mean +- std, accuracies in percent.
std::string FormatEvalTable(const EvalReport& r);

}  // namespace grasp
