// grasp train | study | study-report, and the REM model's side of grasp detect. The only app file that includes
// libtorch headers (through detect/net); the rest of apps/ reaches the model through app_util.h.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "apps/app_util.h"
#include <grasp/detect/eval.h>
#include <grasp/core/image_io.h>
#include <grasp/core/json_io.h>
#include <grasp/detect/net/trainer.h>
#include <grasp/detect/overlay.h>
#include <grasp/core/plot.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/split.h>
#include <grasp/sim/synth.h>

namespace grasp::app {

namespace fs = std::filesystem;

namespace {

std::string Duration(double s) {
  std::ostringstream o;
  const long t = static_cast<long>(s);
  if (t >= 3600) o << t / 3600 << "h" << std::setw(2) << std::setfill('0') << (t % 3600) / 60 << "m";
  else if (t >= 60) o << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else o << t << "s";
  return o.str();
}

// A one-line progress bar on stderr (redrawn at most twice a second on a terminal, once per epoch otherwise), and
// one line per finished epoch.
std::function<void(const net::TrainProgress&)> ProgressPrinter(const std::string& label) {
  const bool tty = isatty(2);
  auto last = std::make_shared<std::chrono::steady_clock::time_point>();
  return [=](const net::TrainProgress& p) {
    if (p.finished) {
      const net::EpochLog& e = *p.finished;
      if (tty) std::cerr << "\r\033[K";
      std::cerr << label << "epoch " << e.epoch << "/" << p.epochs << "  loss " << std::fixed << std::setprecision(3)
                << e.loss << "  lr " << std::scientific << std::setprecision(2) << e.lr << std::fixed;
      if (e.val_accuracy[0] >= 0)
        std::cerr << "  val@0.25 " << std::setprecision(1) << 100 * e.val_accuracy[0] << "%";
      std::cerr << "  " << std::setprecision(1) << e.seconds << " s  ETA " << Duration(p.eta_s) << "\n";
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!tty || now - *last < std::chrono::milliseconds(500)) return;
    *last = now;
    const int width = 30, done = width * p.step / std::max(1, p.steps);
    std::cerr << "\r\033[K" << label << "epoch " << p.epoch << "/" << p.epochs << " [" << std::string(done, '#')
              << std::string(width - done, '.') << "] " << p.step << "/" << p.steps << "  loss " << std::fixed
              << std::setprecision(3) << p.loss << "  " << std::setprecision(1) << p.images_per_s << " img/s  ETA "
              << Duration(p.eta_s) << std::flush;
  };
}

std::vector<net::TrainSample> Encode(const Dataset& ds, const std::vector<std::string>& ids,
                                     const RgbdEncodingOptions& enc) {
  std::vector<net::TrainSample> out;
  for (const std::string& id : ids) {
    const Sample* s = ds.Find(id);
    if (!s) throw InputError(ds.root.string() + ": no sample " + id);
    out.push_back(net::EncodeSample(*s, enc));
  }
  return out;
}

std::vector<std::string> AllIds(const Dataset& ds) {
  std::vector<std::string> ids;
  for (const Sample& s : ds.samples) ids.push_back(s.id);
  return ids;
}

// The synthetic scenes a config asks for, generated once into `dir` (reused when it already holds them).
std::vector<net::TrainSample> SynthSamples(const net::TrainConfig& cfg, const fs::path& dir) {
  if (cfg.synth_count == 0) return {};
  const fs::path d = dir / ("synth_" + std::to_string(cfg.synth_count) + "_seed" + std::to_string(cfg.synth_seed));
  if (!fs::exists(d / "scene.json")) {
    std::cerr << "generating " << cfg.synth_count << " synthetic scenes -> " << d.string() << "\n";
    sim::WriteSynthDataset(d, cfg.synth_count, cfg.synth_seed, sim::SynthOptions{});
  }
  const Dataset ds = LoadDataset(d);
  return Encode(ds, AllIds(ds), cfg.encoding);
}

// Every sample of the datasets a config lists (data.datasets), added to each run's training images.
std::vector<net::TrainSample> ConfigDatasetSamples(const net::TrainConfig& cfg) {
  std::vector<net::TrainSample> out;
  for (const net::ExtraDataset& e : cfg.datasets) {
    const fs::path dir = cfg.Resolve(e.path);
    const Dataset ds = LoadDatasetOfKind(dir, e.kind);
    PrintWarnings(ds.warnings, 5);
    const auto t0 = std::chrono::steady_clock::now();
    const auto enc = Encode(ds, AllIds(ds), cfg.encoding);
    std::cerr << dir.string() << " (" << ds.format << "): " << enc.size() << " training images added ("
              << std::fixed << std::setprecision(1)
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s to encode)\n";
    out.insert(out.end(), enc.begin(), enc.end());
  }
  return out;
}

// Synthetic scenes and the config's datasets: what every run of a config trains on besides its real images.
std::vector<net::TrainSample> AddedSamples(const net::TrainConfig& cfg, const fs::path& dir) {
  std::vector<net::TrainSample> a = SynthSamples(cfg, dir);
  std::vector<net::TrainSample> b = ConfigDatasetSamples(cfg);
  a.insert(a.end(), std::make_move_iterator(b.begin()), std::make_move_iterator(b.end()));
  return a;
}

ImagePredictions ToImagePredictions(const std::string& id, const net::Detection& d, double threshold) {
  ImagePredictions ip;
  ip.id = id;
  for (const GraspRect& r : d.ranked) {
    PredictedGrasp g;
    g.rect = r;
    g.extra["candidate"] = r.score >= threshold;
    ip.grasps.push_back(g);
  }
  return ip;
}

struct FoldRun {
  net::TrainResult result;
  Predictions test;
};

FoldRun RunFold(const net::TrainConfig& cfg, const Dataset& ds, const Fold& fold,
                const std::vector<net::TrainSample>& synth, const fs::path& dir, bool resume,
                const std::string& label) {
  std::vector<net::TrainSample> train = Encode(ds, fold.train, cfg.encoding);
  train.insert(train.end(), synth.begin(), synth.end());
  const std::vector<net::TrainSample> val = Encode(ds, fold.val, cfg.encoding);
  std::cerr << label << fold.train.size() << " training images (+" << synth.size() << " synthetic or from the config's datasets), " << fold.val.size()
            << " validation, " << fold.test.size() << " test\n";
  FoldRun r;
  r.result = net::Train(cfg, train, val, dir, resume, ProgressPrinter(label));
  net::Detector det = net::Detector::Load(r.result.best_model);
  for (const std::string& id : fold.test) {
    const Sample* s = ds.Find(id);
    r.test.images.push_back(ToImagePredictions(id, det.Detect(ReadColor(s->rgb_path), LoadSampleDepth(*s)), 0.25));
  }
  SavePredictions(dir / "test_predictions.json", r.test);
  return r;
}

// A run's validation curve at IoU 0.25 from its log.csv (epoch, ..., val_acc_025 in column 10), in percent.
PlotSeries ValidationCurve(const fs::path& log_csv, const std::string& label) {
  PlotSeries s{label, {}, {}};
  std::istringstream csv(ReadTextFile(log_csv));
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::vector<std::string> c;
    std::stringstream ls(line);
    for (std::string v; std::getline(ls, v, ',');) c.push_back(v);
    if (c.size() < 10 || c[9].empty()) continue;
    s.x.push_back(std::stoi(c[0])), s.y.push_back(100 * std::stod(c[9]));
  }
  return s;
}

// Accuracy table of one study in Markdown, from its merged evaluation.
std::string StudyMarkdown(const std::string& title, const EvalReport& r, const std::vector<int>& best_epochs) {
  std::ostringstream o;
  o << "### " << title << "\n\n| fold | test images | IoU 0.25 | IoU 0.30 | IoU 0.35 | best epoch (validation) |\n"
    << "|---|---|---|---|---|---|\n" << std::fixed << std::setprecision(1);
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

}  // namespace

Predictions DetectDatasetWithModel(const std::string& model_path, const Dataset& ds, double threshold) {
  net::Detector det = net::Detector::Load(model_path);
  net::DetectOptions opt;
  opt.candidate_threshold = threshold;
  Predictions p;
  for (const Sample& s : ds.samples)
    p.images.push_back(
        ToImagePredictions(s.id, det.Detect(ReadColor(s.rgb_path), LoadSampleDepth(s), opt), threshold));
  return p;
}

ImagePredictions DetectImageWithModel(const std::string& model_path, const std::string& id, const cv::Mat& bgr,
                                      const cv::Mat& depth_m, double threshold) {
  net::Detector det = net::Detector::Load(model_path);
  net::DetectOptions opt;
  opt.candidate_threshold = threshold;
  return ToImagePredictions(id, det.Detect(bgr, depth_m, opt), threshold);
}

void AddTrain(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string config, split, out;
    std::vector<std::string> datasets;
    int fold = -1;
    double val_fraction = 0.2;
    uint64_t val_seed = 0;
    std::string val_by = "image";
    bool resume = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("train", "Train the REM detector (config file, checkpoints, resume, validation)");
  sub->add_option("--config", o->config, "Training config (grasp-train/1 JSON)")->required();
  sub->add_option("--dataset", o->datasets, "Cornell-layout dataset folder(s)")->required();
  sub->add_option("--split", o->split, "Split file (grasp split): train on a fold's train part, select on its val");
  sub->add_option("--fold", o->fold, "Fold of --split");
  sub->add_option("--out", o->out, "Run folder")->required();
  sub->add_flag("--resume", o->resume, "Continue from the run folder's checkpoint");
  sub->add_option("--val-fraction", o->val_fraction,
                  "Without --split: share of the (first) dataset's samples held out to choose the epoch")
      ->check(CLI::Range(0.0, 0.9));
  sub->add_option("--val-seed", o->val_seed, "Seed of that hold-out");
  sub->add_option("--val-by", o->val_by, "Hold out images (image) or whole objects (object)")
      ->check(CLI::IsMember({"image", "object"}));
  cmds.push_back({sub, [o]() {
                    const net::TrainConfig cfg = net::LoadTrainConfig(o->config);
                    if (!o->split.empty() && o->datasets.size() != 1)
                      throw InputError("--split goes with exactly one --dataset");
                    std::vector<net::TrainSample> train, val;
                    for (const std::string& d : o->datasets) {
                      const Dataset ds = LoadDatasetVerbose(d);
                      if (o->split.empty()) {
                        // A seeded hold-out of the first dataset for model selection; the rest trains.
                        const std::vector<std::string> ids = AllIds(ds);
                        const bool first = val.empty() && &d == &o->datasets.front();
                        std::vector<std::string> tr, va;
                        if (o->val_by == "object") {
                          // Whole objects held out (several views or images of one object never straddle).
                          std::vector<int> objects;
                          for (const Sample& s : ds.samples) {
                            if (s.object_id < 0)
                              throw InputError(ds.root.string() + ": --val-by object needs object ids; " + s.id +
                                               " has none");
                            objects.push_back(s.object_id);
                          }
                          std::sort(objects.begin(), objects.end());
                          objects.erase(std::unique(objects.begin(), objects.end()), objects.end());
                          const size_t n_obj =
                              first ? static_cast<size_t>(std::lround(o->val_fraction * objects.size())) : 0;
                          const std::vector<size_t> perm = SeededPermutation(objects.size(), o->val_seed);
                          std::set<int> held;
                          for (size_t i = 0; i < n_obj; ++i) held.insert(objects[perm[i]]);
                          for (const Sample& s : ds.samples) (held.count(s.object_id) ? va : tr).push_back(s.id);
                        } else {
                          const size_t n_val =
                              first ? static_cast<size_t>(std::lround(o->val_fraction * ids.size())) : 0;
                          const std::vector<size_t> perm = SeededPermutation(ids.size(), o->val_seed);
                          for (size_t i = 0; i < perm.size(); ++i) (i < n_val ? va : tr).push_back(ids[perm[i]]);
                        }
                        std::sort(va.begin(), va.end());
                        const auto t = Encode(ds, tr, cfg.encoding), v = Encode(ds, va, cfg.encoding);
                        train.insert(train.end(), t.begin(), t.end());
                        val.insert(val.end(), v.begin(), v.end());
                        if (!va.empty()) {
                          nlohmann::json j = va;
                          fs::create_directories(o->out);
                          WriteFileAtomic(fs::path(o->out) / "val_ids.json", j.dump() + "\n");
                        }
                        continue;
                      }
                      const Split split = LoadSplit(o->split);
                      ValidateSplit(split, o->split, &ds);
                      if (o->fold < 0 || o->fold >= static_cast<int>(split.folds.size()))
                        throw InputError("--fold must be in [0, " + std::to_string(split.folds.size()) + ")");
                      const Fold& f = split.folds[o->fold];
                      train = Encode(ds, f.train, cfg.encoding);
                      val = Encode(ds, f.val, cfg.encoding);
                    }
                    const auto synth = AddedSamples(cfg, o->out);
                    train.insert(train.end(), synth.begin(), synth.end());
                    std::cerr << train.size() << " training images, " << val.size() << " validation\n";
                    const net::TrainResult r = net::Train(cfg, train, val, o->out, o->resume, ProgressPrinter(""));
                    std::cout << "best epoch " << r.best_epoch;
                    if (r.best_val_accuracy >= 0) std::cout << " (validation " << 100 * r.best_val_accuracy << " %)";
                    std::cout << " -> " << r.best_model.string() << "\n";
                    return 0;
                  }});
}

void AddStudy(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string config, dataset, out, kind = "image", title;
    int k = 5, fold = -1;
    uint64_t seed = 0;
    double val_fraction = 0.2;
    bool resume = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "study", "k-fold cross validation: train each fold (model chosen on its validation part), predict its test "
               "part, score, and write a Markdown + JSON report");
  sub->add_option("--config", o->config, "Training config (grasp-train/1 JSON)")->required();
  sub->add_option("--dataset", o->dataset, "Cornell-layout dataset folder")->required();
  sub->add_option("--kind", o->kind, "image or object (no object in two parts of a fold)")
      ->check(CLI::IsMember({"image", "object"}));
  sub->add_option("--k", o->k, "Folds")->check(CLI::Range(2, 20));
  sub->add_option("--seed", o->seed, "Split seed");
  sub->add_option("--val-fraction", o->val_fraction, "Of each training part, held out for model selection");
  sub->add_option("--fold", o->fold, "Run only this fold (spread folds over machines; the report is written once "
                                     "every fold's predictions are in the study folder)");
  sub->add_option("--title", o->title, "Title of the report (default: the config's variant)");
  sub->add_option("--out", o->out, "Study folder")->required();
  sub->add_flag("--resume", o->resume, "Continue interrupted folds from their checkpoints");
  cmds.push_back({sub, [o]() {
                    const net::TrainConfig cfg = net::LoadTrainConfig(o->config);
                    const Dataset ds = LoadDatasetVerbose(o->dataset);
                    SplitOptions so;
                    so.kind = SplitKindFromString(o->kind), so.k = o->k, so.seed = o->seed;
                    so.val_fraction = o->val_fraction;
                    so.Check();
                    const Split split = MakeSplit(ds, so);
                    const fs::path out = o->out;
                    fs::create_directories(out);
                    if (fs::exists(out / "split.json")) {
                      if (ToJson(LoadSplit(out / "split.json")) != ToJson(split))
                        throw InputError((out / "split.json").string() +
                                         ": the study folder holds a different split (other kind, k, seed or data)");
                    } else {
                      SaveSplit(out / "split.json", split);
                    }
                    const auto synth = AddedSamples(cfg, out);
                    for (const Fold& f : split.folds) {
                      if (o->fold >= 0 && f.index != o->fold) continue;
                      const fs::path dir = out / ("fold_" + std::to_string(f.index));
                      if (fs::exists(dir / "test_predictions.json") && !o->resume) {
                        std::cerr << "fold " << f.index << ": done already (" << dir.string() << ")\n";
                        continue;
                      }
                      RunFold(cfg, ds, f, synth, dir, o->resume || fs::exists(dir / "last.pt"),
                              "[fold " + std::to_string(f.index) + "] ");
                    }
                    // The report, once every fold has predicted its test part.
                    Predictions all;
                    std::vector<int> best;
                    std::vector<PlotSeries> curves;
                    for (const Fold& f : split.folds) {
                      const fs::path dir = out / ("fold_" + std::to_string(f.index));
                      if (!fs::exists(dir / "test_predictions.json")) {
                        std::cout << "fold " << f.index << " not run yet: report waits for every fold\n";
                        return 0;
                      }
                      const Predictions p = LoadPredictions(dir / "test_predictions.json");
                      all.images.insert(all.images.end(), p.images.begin(), p.images.end());
                      const PlotSeries c = ValidationCurve(dir / "log.csv", "fold " + std::to_string(f.index));
                      size_t at = 0;  // the first epoch with the best validation accuracy, as Train chose
                      for (size_t e = 1; e < c.y.size(); ++e)
                        if (c.y[e] > c.y[at]) at = e;
                      best.push_back(c.y.empty() ? 0 : static_cast<int>(c.x[at]));
                      curves.push_back(c);
                    }
                    EvalOptions eo;
                    eo.split = &split;
                    const EvalReport r = Evaluate(ds, all, eo);
                    const nlohmann::json net_cfg = net::ToJson(cfg.net);
                    const std::string title =
                        !o->title.empty() ? o->title
                                          : net_cfg["angle_head"].get<std::string>() + (cfg.net.rem ? " + REM" : "") +
                                                ", " + std::to_string(cfg.net.anchors) + " anchor(s), width " +
                                                net_cfg["width"].dump() + ", " + o->kind + "-wise";
                    nlohmann::json j = ToJson(r);
                    j["title"] = title;
                    j["config"] = ToJson(cfg);
                    j["best_epochs"] = best;
                    WriteFileAtomic(out / "report.json", j.dump(1) + "\n");
                    WriteFileAtomic(out / "report.md", StudyMarkdown(title, r, best));
                    PlotOptions po;
                    po.title = title + ": validation";
                    WriteImageAtomic(out / "val_accuracy.png", DrawLinePlot(curves, po));
                    std::cout << StudyMarkdown(title, r, best) << "-> " << (out / "report.md").string() << "\n";
                    return 0;
                  }});
}

void AddStudyReport(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::vector<std::string> studies;
    std::string out, plot;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "study-report", "One table over several studies (the paper's Tables I/II) and their mean validation curves "
                      "(its Fig. 5)");
  sub->add_option("--study", o->studies, "Study folders (each with report.json)")->required();
  sub->add_option("--out", o->out, "Markdown file to write")->required();
  sub->add_option("--plot", o->plot, "PNG of the mean validation curve per study");
  cmds.push_back({sub, [o]() {
                    std::ostringstream md;
                    md << "| study | folds | IoU 0.25 | IoU 0.30 | IoU 0.35 |\n|---|---|---|---|---|\n"
                       << std::fixed << std::setprecision(1);
                    std::vector<PlotSeries> curves;
                    for (const std::string& s : o->studies) {
                      const nlohmann::json j = ReadJsonFile(fs::path(s) / "report.json");
                      const EvalReport r = EvalReportFromJson(j, s + "/report.json");
                      md << "| " << j.value("title", s) << " | " << r.folds.size();
                      for (size_t t = 0; t < r.thresholds.size(); ++t) {
                        md << " | " << 100 * r.mean[t];
                        if (r.std[t]) md << " ± " << 100 * *r.std[t];
                      }
                      md << " |\n";
                      // Mean validation curve over the folds.
                      PlotSeries mean{j.value("title", s), {}, {}};
                      std::vector<int> count;
                      for (const FoldScore& f : r.folds) {
                        const fs::path log = fs::path(s) / ("fold_" + std::to_string(f.fold)) / "log.csv";
                        if (!fs::exists(log)) {  // a study committed without its runs: its row, no curve
                          std::cerr << "note: " << log.string() << " not there: fold " << f.fold
                                    << " is left out of the mean validation curve\n";
                          continue;
                        }
                        const PlotSeries c = ValidationCurve(log, "");
                        for (size_t e = 0; e < c.y.size(); ++e) {
                          if (mean.y.size() <= e) mean.x.push_back(c.x[e]), mean.y.push_back(0), count.push_back(0);
                          mean.y[e] += c.y[e], ++count[e];
                        }
                      }
                      for (size_t e = 0; e < mean.y.size(); ++e) mean.y[e] /= std::max(1, count[e]);
                      if (!mean.y.empty()) curves.push_back(mean);
                    }
                    WriteFileAtomic(o->out, md.str());
                    if (!o->plot.empty()) {
                      PlotOptions po;
                      po.title = "validation top-1 at IoU 0.25, mean over folds";
                      WriteImageAtomic(o->plot, DrawLinePlot(curves, po));
                    }
                    std::cout << md.str();
                    return 0;
                  }});
}

}  // namespace grasp::app
