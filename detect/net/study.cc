#include <grasp/detect/net/study.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/detect/split_io.h>
#include <grasp/detect/net/study_io.h>

namespace grasp::net {

namespace fs = std::filesystem;

fs::path SynthDatasetDir(const TrainConfig& cfg, const fs::path& dir) {
  return dir / ("synth_" + std::to_string(cfg.synth_count) + "_seed" + std::to_string(cfg.synth_seed));
}

AddedSamples LoadAddedSamples(const TrainConfig& cfg, const fs::path& synth_dir) {
  AddedSamples a;
  if (cfg.synth_count > 0) a.samples = EncodeAll(LoadDataset(synth_dir), cfg.encoding);
  for (const ExtraDataset& e : cfg.datasets) {
    AddedDataset d;
    d.dir = cfg.Resolve(e.path);
    const Dataset ds = LoadDatasetOfKind(d.dir, e.kind);
    d.format = ds.format;
    d.warnings = ds.warnings;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<TrainSample> enc = EncodeAll(ds, cfg.encoding);
    d.encode_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    d.images = enc.size();
    a.samples.insert(a.samples.end(), std::make_move_iterator(enc.begin()), std::make_move_iterator(enc.end()));
    a.datasets.push_back(std::move(d));
  }
  return a;
}

HoldOut HoldOutForValidation(const Dataset& ds, double fraction, uint64_t seed, bool by_object) {
  HoldOut h;
  if (by_object) {
    // Whole objects held out (several views or images of one object never straddle).
    std::vector<int> objects;
    for (const Sample& s : ds.samples) {
      if (s.object_id < 0)
        throw InputError(ds.root.string() + ": a hold-out by object needs object ids; " + s.id + " has none");
      objects.push_back(s.object_id);
    }
    std::sort(objects.begin(), objects.end());
    objects.erase(std::unique(objects.begin(), objects.end()), objects.end());
    const size_t n_obj = static_cast<size_t>(std::lround(fraction * objects.size()));
    const std::vector<size_t> perm = SeededPermutation(objects.size(), seed);
    std::set<int> held;
    for (size_t i = 0; i < n_obj; ++i) held.insert(objects[perm[i]]);
    for (const Sample& s : ds.samples) (held.count(s.object_id) ? h.val : h.train).push_back(s.id);
  } else {
    std::vector<std::string> ids;
    for (const Sample& s : ds.samples) ids.push_back(s.id);
    const size_t n_val = static_cast<size_t>(std::lround(fraction * ids.size()));
    const std::vector<size_t> perm = SeededPermutation(ids.size(), seed);
    for (size_t i = 0; i < perm.size(); ++i) (i < n_val ? h.val : h.train).push_back(ids[perm[i]]);
  }
  std::sort(h.val.begin(), h.val.end());
  return h;
}

TrainingSet AssembleTrainingSet(const TrainConfig& cfg, const std::vector<Dataset>& datasets,
                                const TrainingSetOptions& opt) {
  TrainingSet set;
  if (!opt.split_file.empty()) {
    if (datasets.size() != 1) throw InputError("--split goes with exactly one --dataset");
    const Dataset& ds = datasets.front();
    const Split split = LoadSplit(opt.split_file);
    ValidateSplit(split, opt.split_file.string(), &ds);
    if (opt.fold < 0 || opt.fold >= static_cast<int>(split.folds.size()))
      throw InputError("--fold must be in [0, " + std::to_string(split.folds.size()) + ")");
    const Fold& f = split.folds[opt.fold];
    set.train = EncodeSamples(ds, f.train, cfg.encoding);
    set.val = EncodeSamples(ds, f.val, cfg.encoding);
    return set;
  }
  for (const Dataset& ds : datasets) {
    const bool first = &ds == &datasets.front();
    const HoldOut h = HoldOutForValidation(ds, first ? opt.val_fraction : 0.0, opt.val_seed, opt.val_by_object);
    const auto t = EncodeSamples(ds, h.train, cfg.encoding);
    const auto v = EncodeSamples(ds, h.val, cfg.encoding);
    set.train.insert(set.train.end(), t.begin(), t.end());
    set.val.insert(set.val.end(), v.begin(), v.end());
    set.val_ids.insert(set.val_ids.end(), h.val.begin(), h.val.end());
  }
  return set;
}

ImagePredictions ToImagePredictions(const std::string& id, const Detection& d, double threshold) {
  return RankedPredictions(id, d.ranked, threshold);
}

PlotSeries ValidationCurve(const fs::path& log_csv, const std::string& label) {
  PlotSeries s{label, {}, {}};
  for (const EpochLog& e : ReadTrainLog(log_csv))
    if (e.val_accuracy[0] >= 0) s.x.push_back(e.epoch), s.y.push_back(100 * e.val_accuracy[0]);
  return s;
}

std::string StudyMarkdown(const std::string& title, const EvalReport& r, const std::vector<int>& best_epochs) {
  std::ostringstream o;
  o << "### " << title << "\n\n| fold | test images | IoU 0.25 | IoU 0.30 | IoU 0.35 | best epoch (validation) |\n"
    << "|---|---|---|---|---|---|\n"
    << std::fixed << std::setprecision(1);
  for (size_t f = 0; f < r.folds.size(); ++f) {
    const FoldScore& s = r.folds[f];
    o << "| " << s.fold << " | " << s.n;
    for (size_t t = 0; t < r.thresholds.size(); ++t) o << " | " << 100 * s.Accuracy(t);
    o << " | " << (f < best_epochs.size() ? std::to_string(best_epochs[f]) : "") << " |\n";
  }
  o << "| **mean ± std** | ";
  int n = 0;
  for (const FoldScore& s : r.folds) n += s.n;
  o << n;
  for (size_t t = 0; t < r.thresholds.size(); ++t) {
    o << " | **" << 100 * r.mean[t];
    if (r.std[t]) o << " ± " << 100 * *r.std[t];
    o << "**";
  }
  o << " | |\n";
  return o.str();
}

namespace {

// One fold: train (model chosen on its validation part), then predict its test part with the chosen model.
void RunFold(const TrainConfig& cfg, const Dataset& ds, const Fold& fold, const std::vector<TrainSample>& added,
             const fs::path& dir, bool resume, const StudyHooks& hooks) {
  std::vector<TrainSample> train = EncodeSamples(ds, fold.train, cfg.encoding);
  train.insert(train.end(), added.begin(), added.end());
  const std::vector<TrainSample> val = EncodeSamples(ds, fold.val, cfg.encoding);
  if (hooks.note)
    hooks.note("[fold " + std::to_string(fold.index) + "] " + std::to_string(fold.train.size()) +
               " training images (+" + std::to_string(added.size()) + " synthetic or from the config's datasets), " +
               std::to_string(fold.val.size()) + " validation, " + std::to_string(fold.test.size()) + " test");
  std::function<void(const TrainProgress&)> progress;
  if (hooks.progress) progress = [&](const TrainProgress& p) { hooks.progress(fold.index, p); };
  const TrainResult result = Train(cfg, train, val, dir, resume, progress);
  Detector det = Detector::Load(result.best_model);
  DetectOptions dopt;
  dopt.candidate_threshold = 0, dopt.max_candidates = hooks.test.candidates;
  const FrameFn frame = [&det, &dopt](const cv::Mat& bgr, const cv::Mat& depth) {
    return det.Detect(bgr, depth, dopt).ranked;
  };
  Predictions test;
  if (hooks.test.predict) {
    test = hooks.test.predict(frame, ds, fold.test);
  } else {
    for (const std::string& id : fold.test) {
      const Sample* s = ds.Find(id);
      test.images.push_back(ToImagePredictions(id, det.Detect(ReadColor(s->rgb_path), LoadSampleDepth(*s)), 0.25));
    }
  }
  SavePredictions(dir / "test_predictions.json", test);
}

fs::path FoldDir(const fs::path& out, int fold) { return out / ("fold_" + std::to_string(fold)); }

}  // namespace

Split StudySplit(const Dataset& ds, const SplitOptions& opt, const fs::path& out, bool must_exist) {
  opt.Check();
  const Split split = MakeSplit(ds, opt);
  const fs::path path = out / "split.json";
  if (fs::exists(path)) {
    if (!SameSplitJson(LoadSplit(path), split))
      throw InputError(path.string() + ": the study folder holds a different split (other kind, k, seed or data)");
  } else if (must_exist) {
    throw InputError(path.string() + ": no such file: " + out.string() + " is not a study folder (yet)");
  } else {
    CreateOutputFolder(out);
    SaveSplit(path, split);
  }
  return split;
}

namespace {

StudyMerge MergeFolds(const TrainConfig& cfg, const Dataset& ds, const fs::path& out, const StudyOptions& opt,
                      const Split& split) {
  StudyMerge m;
  for (const Fold& f : split.folds) {
    const fs::path dir = FoldDir(out, f.index);
    if (fs::exists(dir / "test_predictions.json")) continue;
    m.missing_folds.push_back(f.index);
    m.missing.push_back("fold " + std::to_string(f.index) + ": " +
                        (fs::exists(dir)
                             ? "started, but no test predictions (failed, killed or still running): " + dir.string()
                             : "not started (no " + dir.string() + ")"));
  }
  if (!m.missing_folds.empty()) return m;
  Predictions all;
  StudyReport rep;
  std::vector<PlotSeries> curves;
  for (const Fold& f : split.folds) {
    const fs::path dir = FoldDir(out, f.index);
    const Predictions p = LoadPredictions(dir / "test_predictions.json");
    all.images.insert(all.images.end(), p.images.begin(), p.images.end());
    const PlotSeries c = ValidationCurve(dir / "log.csv", "fold " + std::to_string(f.index));
    size_t at = 0;  // the first epoch with the best validation accuracy, as Train chose
    for (size_t e = 1; e < c.y.size(); ++e)
      if (c.y[e] > c.y[at]) at = e;
    rep.best_epochs.push_back(c.y.empty() ? 0 : static_cast<int>(c.x[at]));
    curves.push_back(c);
  }
  EvalOptions eo;
  eo.split = &split;
  rep.eval = Evaluate(ds, all, eo);
  rep.title = !opt.title.empty() ? opt.title : StudyTitle(cfg, opt.split.kind);
  SaveStudyReport(out / "report.json", rep, cfg);
  rep.markdown = StudyMarkdown(rep.title, rep.eval, rep.best_epochs);
  rep.markdown_path = out / "report.md";
  WriteFileAtomic(rep.markdown_path, rep.markdown);
  PlotOptions po;
  po.title = rep.title + ": validation";
  WriteImageAtomic(out / "val_accuracy.png", DrawLinePlot(curves, po));
  m.report = std::move(rep);
  return m;
}

}  // namespace

StudyMerge MergeStudy(const TrainConfig& cfg, const Dataset& ds, const fs::path& out, const StudyOptions& opt) {
  return MergeFolds(cfg, ds, out, opt, StudySplit(ds, opt.split, out, true));
}

std::optional<StudyReport> RunStudy(const TrainConfig& cfg, const Dataset& ds, const AddedSamples& added,
                                    const fs::path& out, const StudyOptions& opt, const StudyHooks& hooks,
                                    int* missing_fold) {
  const Split split = StudySplit(ds, opt.split, out);
  for (const Fold& f : split.folds) {
    if (opt.only_fold >= 0 && f.index != opt.only_fold) continue;
    const fs::path dir = FoldDir(out, f.index);
    if (fs::exists(dir / "test_predictions.json") && !opt.resume) {
      if (hooks.note) hooks.note("fold " + std::to_string(f.index) + ": done already (" + dir.string() + ")");
      continue;
    }
    RunFold(cfg, ds, f, added.samples, dir, opt.resume || fs::exists(dir / "last.pt"), hooks);
  }
  // The report, once every fold has predicted its test part.
  StudyMerge m = MergeFolds(cfg, ds, out, opt, split);  // the split RunStudy checked above
  if (!m.report && missing_fold) *missing_fold = m.missing_folds.front();
  return std::move(m.report);
}

StudySummary SummarizeStudies(const std::vector<fs::path>& studies) {
  StudySummary sum;
  std::ostringstream md;
  md << "| study | folds | IoU 0.25 | IoU 0.30 | IoU 0.35 |\n|---|---|---|---|---|\n"
     << std::fixed << std::setprecision(1);
  for (const fs::path& s : studies) {
    std::string title = s.string();
    const EvalReport r = LoadStudyReport(s / "report.json", &title);
    md << "| " << title << " | " << r.folds.size();
    for (size_t t = 0; t < r.thresholds.size(); ++t) {
      md << " | " << 100 * r.mean[t];
      if (r.std[t]) md << " ± " << 100 * *r.std[t];
    }
    md << " |\n";
    // Mean validation curve over the folds.
    PlotSeries mean{title, {}, {}};
    std::vector<int> count;
    for (const FoldScore& f : r.folds) {
      const fs::path log = FoldDir(s, f.fold) / "log.csv";
      if (!fs::exists(log)) {  // a study committed without its runs: its row, no curve
        sum.notes.push_back(log.string() + " not there: fold " + std::to_string(f.fold) +
                            " is left out of the mean validation curve");
        continue;
      }
      const PlotSeries c = ValidationCurve(log, "");
      for (size_t e = 0; e < c.y.size(); ++e) {
        if (mean.y.size() <= e) mean.x.push_back(c.x[e]), mean.y.push_back(0), count.push_back(0);
        mean.y[e] += c.y[e], ++count[e];
      }
    }
    for (size_t e = 0; e < mean.y.size(); ++e) mean.y[e] /= std::max(1, count[e]);
    if (!mean.y.empty()) sum.curves.push_back(mean);
  }
  sum.markdown = md.str();
  return sum;
}

}  // namespace grasp::net
