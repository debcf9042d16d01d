#include <grasp/detect/eval.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include <grasp/core/io_util.h>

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
