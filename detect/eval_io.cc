#include <grasp/detect/eval_io.h>

#include <algorithm>
#include <map>
#include <string>

#include <grasp/core/io_util.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/detect/split_io.h>

namespace grasp {

void SaveEvalReport(const std::filesystem::path& path, const EvalReport& r) {
  WriteFileAtomic(path, ToJson(r).dump(1) + "\n");
}

nlohmann::json ToJson(const EvalReport& r) {
  nlohmann::json j;
  j["format"] = "grasp-eval/1";
  if (r.split)
    j["split"] = {
        {"kind", r.split->kind}, {"k", r.split->k}, {"seed", r.split->seed}, {"fingerprint", r.split->fingerprint}};
  else
    j["split"] = nullptr;
  j["thresholds"] = r.thresholds;
  nlohmann::json mean = nlohmann::json::object(), sd = nlohmann::json::object();
  for (size_t t = 0; t < r.thresholds.size(); ++t) {
    mean[ThresholdKey(r.thresholds[t])] = r.mean[t];
    sd[ThresholdKey(r.thresholds[t])] = r.std[t] ? nlohmann::json(*r.std[t]) : nlohmann::json(nullptr);
  }
  j["mean"] = mean;
  j["std"] = sd;
  j["folds"] = nlohmann::json::array();
  for (const auto& f : r.folds) {
    nlohmann::json c = nlohmann::json::object(), a = nlohmann::json::object();
    for (size_t t = 0; t < r.thresholds.size(); ++t) {
      c[ThresholdKey(r.thresholds[t])] = f.correct[t];
      a[ThresholdKey(r.thresholds[t])] = f.Accuracy(t);
    }
    j["folds"].push_back({{"fold", f.fold}, {"n", f.n}, {"missing", f.missing}, {"correct", c}, {"accuracy", a}});
  }
  return j;
}

EvalReport EvalReportFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  // A study's report.json adds its title, config and best epochs (read by grasp study-report, not here).
  j.Object({"format", "schema", "split", "thresholds", "mean", "std", "folds", "title", "config", "best_epochs"});
  CheckFormatTag(json, "grasp-eval/1", where);
  EvalReport r;
  for (const JsonIn& t : j["thresholds"].Items()) r.thresholds.push_back(t.Number({0, 1, true, false}));
  if (const JsonIn s = j["split"]; !s.IsNull()) {
    s.Object({"kind", "k", "seed", "fingerprint"});
    r.split = SplitIdentity{s["kind"].OneOf({"image", "object"}), s["k"].Int(NumberRange::AtLeast(2)),
                            s["seed"].Uint64(), s["fingerprint"].String()};
  }
  // "mean", "std" and each fold's "accuracy" are derived: Summarize() recomputes them from the counts.
  for (const JsonIn& f : j["folds"].Items()) {
    f.Object({"fold", "n", "missing", "correct", "accuracy"});
    FoldScore fs;
    fs.fold = f["fold"].Int(NumberRange::AtLeast(-1));  // -1: all images as one set
    fs.n = f["n"].Int(NumberRange::NonNegative());
    fs.missing = f["missing"].Int(NumberRange::NonNegative());
    const JsonIn correct = f["correct"];
    for (double t : r.thresholds) fs.correct.push_back(correct[ThresholdKey(t)].Int(NumberRange::NonNegative()));
    // Counts of the fold's n images (which of them is wrong, n or a count, the fold as a whole says).
    if (fs.missing > fs.n)
      f.Fail("missing (" + std::to_string(fs.missing) + ") exceeds n (" + std::to_string(fs.n) + ")");
    for (size_t t = 0; t < fs.correct.size(); ++t)
      if (fs.correct[t] > fs.n)
        f.Fail("correct at " + ThresholdKey(r.thresholds[t]) + " (" + std::to_string(fs.correct[t]) + ") exceeds n (" +
               std::to_string(fs.n) + ")");
    r.folds.push_back(fs);
  }
  r.Summarize();
  return r;
}

EvalReport LoadEvalReport(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  return EvalReportFromJson(j, path.string());
}

EvalReport MergeEvalReports(const std::vector<std::filesystem::path>& paths) {
  if (paths.empty()) throw InputError("merging reports: no report given");
  EvalReport out;
  std::map<int, std::string> fold_file;
  for (size_t i = 0; i < paths.size(); ++i) {
    EvalReport r = LoadEvalReport(paths[i]);
    const JsonPlace where(paths[i].string());
    if (!r.split) where.Key("split").Fail("null: scored without a split; only per-fold reports can be merged");
    if (i == 0) {
      out.thresholds = r.thresholds;
      out.split = r.split;
    } else {
      if (r.thresholds != out.thresholds) where.Key("thresholds").Fail("differ from " + paths[0].string() + "'s");
      if (r.split->kind != out.split->kind || r.split->k != out.split->k || r.split->seed != out.split->seed ||
          r.split->fingerprint != out.split->fingerprint)
        where.Key("split").Fail("scored on another split than " + paths[0].string());
    }
    for (size_t k = 0; k < r.folds.size(); ++k) {
      const FoldScore& f = r.folds[k];
      auto [it, ins] = fold_file.emplace(f.fold, where.source());
      if (!ins)
        where.Key("folds").Index(k).Key("fold").Fail("fold " + std::to_string(f.fold) + " is also in " + it->second);
      out.folds.push_back(f);
    }
  }
  std::sort(out.folds.begin(), out.folds.end(), [](const FoldScore& a, const FoldScore& b) { return a.fold < b.fold; });
  if (static_cast<int>(out.folds.size()) != out.split->k)
    out.warnings.push_back({"", 0,
                            "only " + std::to_string(out.folds.size()) + " of " + std::to_string(out.split->k) +
                                " folds merged; the summary covers those"});
  out.Summarize();
  return out;
}

void EvalFilesOptions::Check() const {
  if (!merge.empty()) {
    if (!dataset.empty() || !predictions.empty())
      throw InputError("--merge combines reports; do not give --dataset or --predictions with it");
    return;
  }
  if (dataset.empty()) throw InputError("--dataset is required (or use --merge)");
  if (predictions.empty()) throw InputError("--predictions is required (or use --merge)");
}

EvalReport EvaluateFiles(const Dataset& ds, const EvalFilesOptions& opt) {
  return EvaluatePredictions(ds, LoadPredictions(opt.predictions), opt);
}

EvalReport EvaluatePredictions(const Dataset& ds, const Predictions& p, const EvalFilesOptions& opt) {
  Split split;
  EvalOptions eo;
  eo.thresholds = opt.thresholds;
  if (!opt.split_file.empty()) {
    split = LoadSplit(opt.split_file);
    if (!opt.split_kind.empty() && SplitKindFromString(opt.split_kind) != split.kind)
      throw InputError("--split " + opt.split_kind + " contradicts " + opt.split_file + " (a " + ToString(split.kind) +
                       "-wise split)");
    eo.split = &split;
  } else if (!opt.split_kind.empty()) {
    SplitOptions so;
    so.kind = SplitKindFromString(opt.split_kind);
    so.k = opt.folds;
    so.seed = opt.seed;
    so.val_fraction = opt.val_fraction;
    split = MakeSplit(ds, so);
    eo.split = &split;
  }
  if (opt.fold >= 0) eo.only_fold = opt.fold;
  return Evaluate(ds, p, eo);
}

}  // namespace grasp
