// Top-1 scoring of predictions under the Cornell rectangle metric, per fold of a split, with the paper's summary:
// the mean of the per-fold accuracies and their sample standard deviation. The report's JSON ("grasp-eval/1") is
// in eval_io.h.
#pragma once

#include <optional>
#include <string>
#include <vector>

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
// A plain-text table: one row per fold, then mean +- std, accuracies in percent.
std::string FormatEvalTable(const EvalReport& r);

}  // namespace grasp
