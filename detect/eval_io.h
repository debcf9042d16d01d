// The JSON of eval.h's report ("grasp-eval/1"): writing it, reading it back checked, and merging the per-fold
// reports of one split from their files.
//   {"format": "grasp-eval/1" ("schema" in older files, also read), "split": null | {"kind": "image", "k": 5, "seed": 0, "fingerprint": "..."},
//    "thresholds": [0.25, 0.3, 0.35],
//    "mean": {"0.25": .., "0.30": .., "0.35": ..}, "std": {"0.25": .. | null, ...},
//    "folds": [{"fold": 0, "n": 16, "missing": 0, "correct": {"0.25": 15, ...}, "accuracy": {"0.25": .., ...}}]}
// Accuracies are fractions in [0, 1]. "fold" is -1 when all images are scored as one set. The standard deviation
// is null when fewer than two folds were scored (it is not determined).
#pragma once

#include <filesystem>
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

}  // namespace grasp
