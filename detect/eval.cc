#include <grasp/detect/eval.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>

namespace grasp {

std::string ThresholdKey(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", t);
  return buf;
}

SplitIdentity IdentityOf(const Split& s) {
  // FNV-1a over the test lists: two split files with the same folds have the same fingerprint.
  uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const std::string& str) {
    for (unsigned char c : str) {
      h ^= c;
      h *= 1099511628211ULL;
    }
    h ^= 0xff;
    h *= 1099511628211ULL;
  };
  for (const Fold& f : s.folds) {
    mix("fold" + std::to_string(f.index));
    for (const auto& id : f.test) mix(id);
  }
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return {ToString(s.kind), s.k, s.seed, buf};
}

void EvalReport::Summarize() {
  const size_t nt = thresholds.size();
  mean.assign(nt, 0.0);
  std.assign(nt, std::nullopt);
  if (folds.empty()) return;
  for (size_t t = 0; t < nt; ++t) {
    double sum = 0;
    for (const auto& f : folds) sum += f.Accuracy(t);
    mean[t] = sum / folds.size();
    if (folds.size() >= 2) {
      double ss = 0;
      for (const auto& f : folds) ss += (f.Accuracy(t) - mean[t]) * (f.Accuracy(t) - mean[t]);
      std[t] = std::sqrt(ss / (folds.size() - 1));
    }
  }
}

namespace {

FoldScore ScoreIds(const Dataset& ds, const Predictions& pred, const std::vector<std::string>& ids,
                   const EvalOptions& opt, int fold) {
  FoldScore fs;
  fs.fold = fold;
  fs.correct.assign(opt.thresholds.size(), 0);
  for (const auto& id : ids) {
    const Sample* s = ds.Find(id);
    if (!s) throw InputError("split names sample " + id + " which the dataset " + ds.root.string() + " lacks");
    if (s->positives.empty()) continue;  // not labelled: not scored (the independent scorer does the same)
    ++fs.n;
    const ImagePredictions* ip = pred.Find(id);
    if (!ip || ip->grasps.empty()) {
      ++fs.missing;
      continue;
    }
    const GraspRect& top = ip->grasps.front().rect;
    MetricOptions mo;
    mo.max_angle_diff_rad = opt.max_angle_diff_rad;
    const double iou = BestMatchingIoU(top, s->positives, mo);
    for (size_t t = 0; t < opt.thresholds.size(); ++t)
      if (iou > opt.thresholds[t]) ++fs.correct[t];
  }
  return fs;
}

}  // namespace

EvalReport Evaluate(const Dataset& ds, const Predictions& pred, const EvalOptions& opt) {
  if (opt.thresholds.empty()) throw InputError("thresholds: at least one threshold is needed");
  for (double t : opt.thresholds)
    if (!(t >= 0 && t < 1)) throw InputError("thresholds: " + std::to_string(t) + " is not in [0, 1)");
  EvalReport r;
  r.thresholds = opt.thresholds;
  for (const auto& im : pred.images)
    if (!ds.Find(im.id))
      r.warnings.push_back({"", 0, "prediction for image " + im.id + " which is not in the dataset"});
  if (!opt.split) {
    if (opt.only_fold) throw InputError("only_fold: scoring one fold needs a split");
    std::vector<std::string> ids;
    for (const auto& s : ds.samples) ids.push_back(s.id);
    r.folds.push_back(ScoreIds(ds, pred, ids, opt, -1));
  } else {
    ValidateSplit(*opt.split, "split", &ds);
    r.split = IdentityOf(*opt.split);
    for (const Fold& f : opt.split->folds) {
      if (opt.only_fold && *opt.only_fold != f.index) continue;
      r.folds.push_back(ScoreIds(ds, pred, f.test, opt, f.index));
    }
    if (r.folds.empty())
      throw InputError("only_fold " + std::to_string(*opt.only_fold) + ": the split has folds 0.." +
                       std::to_string(opt.split->k - 1));
  }
  r.Summarize();
  return r;
}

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

std::string FormatEvalTable(const EvalReport& r) {
  std::ostringstream os;
  char buf[64];
  os << "fold    images  missing";
  for (double t : r.thresholds) os << "   IoU>" << ThresholdKey(t);
  os << "\n";
  for (const auto& f : r.folds) {
    std::snprintf(buf, sizeof buf, "%-6s  %6d  %7d", f.fold < 0 ? "all" : std::to_string(f.fold).c_str(), f.n,
                  f.missing);
    os << buf;
    for (size_t t = 0; t < r.thresholds.size(); ++t) {
      std::snprintf(buf, sizeof buf, "   %7.1f%%", 100.0 * f.Accuracy(t));
      os << buf;
    }
    os << "\n";
  }
  os << "mean ± std              ";
  for (size_t t = 0; t < r.thresholds.size(); ++t) {
    if (r.std[t])
      std::snprintf(buf, sizeof buf, "  %5.1f±%.1f%%", 100.0 * r.mean[t], 100.0 * *r.std[t]);
    else
      std::snprintf(buf, sizeof buf, "  %5.1f%% ± —  ", 100.0 * r.mean[t]);
    os << buf;
  }
  os << "\n";
  return os.str();
}

}  // namespace grasp
