// grasp train | study | study-report, and the REM model's side of grasp detect: options, library calls (detect/net's
// trainer.h and study.h), printing. Compiled only with GRASP_WITH_TORCH (cmd_net_off.cc stands in otherwise); the
// rest of apps/ reaches the model through app_util.h.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include <unistd.h>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/core/image_io.h>
#include <grasp/core/plot.h>
#include <grasp/detect/net/study.h>
#include <grasp/detect/net/config_io.h>
#include <grasp/detect/net/trainer.h>
#include <grasp/detect/net/trainer_io.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/split.h>
#include <grasp/sim/synth.h>

namespace grasp::app {

namespace fs = std::filesystem;

namespace {

std::string Duration(double s) {
  std::ostringstream o;
  const long t = static_cast<long>(s);
  if (t >= 3600)
    o << t / 3600 << "h" << std::setw(2) << std::setfill('0') << (t % 3600) / 60 << "m";
  else if (t >= 60)
    o << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else
    o << t << "s";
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
      if (e.val_accuracy[0] >= 0) std::cerr << "  val@0.25 " << std::setprecision(1) << 100 * e.val_accuracy[0] << "%";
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

// The config's synthetic scenes (generated once into `dir`, reused when already there) and data.datasets, with a
// line per dataset on stderr: what every run of the config trains on besides its real images.
net::AddedSamples AddedSamples(const net::TrainConfig& cfg, const fs::path& dir) {
  const fs::path synth = net::SynthDatasetDir(cfg, dir);
  if (cfg.synth_count > 0 && !fs::exists(synth / "scene.json")) {
    std::cerr << "generating " << cfg.synth_count << " synthetic scenes -> " << synth.string() << "\n";
    sim::WriteSynthDataset(synth, cfg.synth_count, cfg.synth_seed, sim::SynthOptions{});
  }
  net::AddedSamples a = net::LoadAddedSamples(cfg, synth);
  for (const net::AddedDataset& d : a.datasets) {
    PrintWarnings(d.warnings, 5);
    std::cerr << d.dir.string() << " (" << d.format << "): " << d.images << " training images added (" << std::fixed
              << std::setprecision(1) << d.encode_seconds << " s to encode)\n";
  }
  return a;
}

}  // namespace

bool NetworkBuilt() { return true; }

Predictions DetectDatasetWithModel(const std::string& model_path, const Dataset& ds, double threshold) {
  net::Detector det = net::Detector::Load(model_path);
  net::DetectOptions opt;
  opt.candidate_threshold = threshold;
  Predictions p;
  for (const Sample& s : ds.samples)
    p.images.push_back(
        net::ToImagePredictions(s.id, det.Detect(ReadColor(s.rgb_path), LoadSampleDepth(s), opt), threshold));
  return p;
}

ImagePredictions DetectImageWithModel(const std::string& model_path, const std::string& id, const cv::Mat& bgr,
                                      const cv::Mat& depth_m, double threshold) {
  net::Detector det = net::Detector::Load(model_path);
  net::DetectOptions opt;
  opt.candidate_threshold = threshold;
  return net::ToImagePredictions(id, det.Detect(bgr, depth_m, opt), threshold);
}

std::function<std::vector<GraspRect>(const cv::Mat&, const cv::Mat&)> FrameDetectorWithModel(
    const std::string& model_path, double threshold, double* px_per_m, int max_candidates, std::string* scale_note) {
  auto det = std::make_shared<net::Detector>(net::Detector::Load(model_path));
  const net::ModelScale scale = net::ScaleOf(det->meta());
  if (px_per_m) *px_per_m = scale.px_per_m;
  if (scale_note) *scale_note = scale.Describe();
  net::DetectOptions opt;
  opt.candidate_threshold = threshold;
  opt.max_candidates = max_candidates;
  return [det, opt](const cv::Mat& bgr, const cv::Mat& depth) { return det->Detect(bgr, depth, opt).ranked; };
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
  IntOption(sub->add_option("--fold", o->fold, "Fold of --split"), NumberRange::Closed(0, 1000));
  sub->add_option("--out", o->out, "Run folder")->required();
  sub->add_flag("--resume", o->resume, "Continue from the run folder's checkpoint");
  RealOption(sub->add_option("--val-fraction", o->val_fraction,
                             "Without --split: share of the (first) dataset's samples held out to choose the epoch"),
             NumberRange::Closed(0, 0.9));
  SeedOption(sub->add_option("--val-seed", o->val_seed, "Seed of that hold-out"));
  sub->add_option("--val-by", o->val_by, "Hold out images (image) or whole objects (object)")
      ->check(CLI::IsMember({"image", "object"}));
  cmds.push_back({sub, [o]() {
                    const net::TrainConfig cfg = net::LoadTrainConfig(o->config);
                    std::vector<Dataset> datasets;
                    for (const std::string& d : o->datasets) datasets.push_back(LoadDatasetVerbose(d));
                    net::TrainingSetOptions to;
                    to.split_file = o->split, to.fold = o->fold, to.val_fraction = o->val_fraction;
                    to.val_seed = o->val_seed, to.val_by_object = o->val_by == "object";
                    net::TrainingSet set = net::AssembleTrainingSet(cfg, datasets, to);
                    std::vector<net::TrainSample>&train = set.train, &val = set.val;
                    if (!set.val_ids.empty()) {
                      CreateOutputFolder(o->out);
                      WriteFileAtomic(fs::path(o->out) / "val_ids.json", nlohmann::json(set.val_ids).dump() + "\n");
                    }
                    const auto added = AddedSamples(cfg, o->out).samples;
                    train.insert(train.end(), added.begin(), added.end());
                    std::cerr << train.size() << " training images, " << val.size() << " validation\n";
                    const net::TrainResult r = net::Train(cfg, train, val, o->out, o->resume, ProgressPrinter(""));
                    std::cout << "best epoch " << r.best_epoch;
                    if (r.best_val_accuracy >= 0) std::cout << " (validation " << 100 * r.best_val_accuracy << " %)";
                    std::cout << " -> " << r.best_model.string() << "\n";
                    return 0;
                  }});
}

void AddModel(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string model, out;
    double set_scale = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "model",
      "Describe a model file (network, input size, training scale); with --set-scale and --out, write a copy "
      "that records the pixel scale it was trained at");
  sub->add_option("model", o->model, "Model file (grasp train's best.pt)")->required();
  RealOption(sub->add_option("--set-scale", o->set_scale,
                             "Pixels per metre at the table of the frames it was trained on (Cornell's: 486.78)"),
             NumberRange::Positive(1e6));
  sub->add_option("--out", o->out, "With --set-scale: the copy to write (may be the model file itself)");
  cmds.push_back({sub, [o]() {
                    if ((o->set_scale > 0) != !o->out.empty()) throw InputError("--set-scale and --out go together");
                    net::Detector det = net::Detector::Load(o->model);
                    net::ModelMeta meta = det.meta();
                    if (o->set_scale > 0) {
                      meta.train_px_per_m = o->set_scale;
                      det.Save(o->out, meta);
                      std::cerr << "wrote " << o->out << "\n";
                    }
                    std::cout << net::ToJson(meta).dump(2) << "\n"
                              << "training scale: " << net::ScaleOf(meta).Describe() << "\n";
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
      "study",
      "k-fold cross validation: train each fold (model chosen on its validation part), predict its test "
      "part, score, and write a Markdown + JSON report");
  sub->add_option("--config", o->config, "Training config (grasp-train/1 JSON)")->required();
  sub->add_option("--dataset", o->dataset, "Cornell-layout dataset folder")->required();
  sub->add_option("--kind", o->kind, "image or object (no object in two parts of a fold)")
      ->check(CLI::IsMember({"image", "object"}));
  IntOption(sub->add_option("--k", o->k, "Folds"), NumberRange::Closed(2, 20));
  SeedOption(sub->add_option("--seed", o->seed, "Split seed"));
  RealOption(sub->add_option("--val-fraction", o->val_fraction, "Of each training part, held out for model selection"),
             {0, 1, false, true});
  IntOption(sub->add_option("--fold", o->fold,
                            "Run only this fold (spread folds over machines; the report is written once "
                            "every fold's predictions are in the study folder)"),
            NumberRange::Closed(0, 1000));
  sub->add_option("--title", o->title, "Title of the report (default: the config's variant)");
  sub->add_option("--out", o->out, "Study folder")->required();
  sub->add_flag("--resume", o->resume, "Continue interrupted folds from their checkpoints");
  cmds.push_back({sub, [o]() {
                    const net::TrainConfig cfg = net::LoadTrainConfig(o->config);
                    const Dataset ds = LoadDatasetVerbose(o->dataset);
                    net::StudyOptions so;
                    so.split.kind = SplitKindFromString(o->kind), so.split.k = o->k, so.split.seed = o->seed;
                    so.split.val_fraction = o->val_fraction;
                    so.split.Check();
                    so.only_fold = o->fold, so.resume = o->resume, so.title = o->title;
                    const fs::path out = o->out;
                    CreateOutputFolder(out);
                    const net::AddedSamples added = AddedSamples(cfg, out);
                    net::StudyHooks hooks;
                    hooks.note = [](const std::string& line) { std::cerr << line << "\n"; };
                    std::map<int, std::function<void(const net::TrainProgress&)>> printers;
                    hooks.progress = [&printers](int fold, const net::TrainProgress& p) {
                      auto it = printers.find(fold);
                      if (it == printers.end())
                        it = printers.emplace(fold, ProgressPrinter("[fold " + std::to_string(fold) + "] ")).first;
                      it->second(p);
                    };
                    int missing = -1;
                    const std::optional<net::StudyReport> r = net::RunStudy(cfg, ds, added, out, so, hooks, &missing);
                    if (!r) {
                      std::cout << "fold " << missing << " not run yet: report waits for every fold\n";
                      return 0;
                    }
                    std::cout << r->markdown << "-> " << r->markdown_path.string() << "\n";
                    return 0;
                  }});
}

void AddStudyReport(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::vector<std::string> studies;
    std::string out, plot;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub =
      app.add_subcommand("study-report",
                         "One table over several studies (the paper's Tables I/II) and their mean validation curves "
                         "(its Fig. 5)");
  sub->add_option("--study", o->studies, "Study folders (each with report.json)")->required();
  sub->add_option("--out", o->out, "Markdown file to write")->required();
  sub->add_option("--plot", o->plot, "PNG of the mean validation curve per study");
  cmds.push_back({sub, [o]() {
                    const net::StudySummary sum =
                        net::SummarizeStudies(std::vector<fs::path>(o->studies.begin(), o->studies.end()));
                    for (const std::string& n : sum.notes) std::cerr << "note: " << n << "\n";
                    WriteFileAtomic(o->out, sum.markdown);
                    if (!o->plot.empty()) {
                      PlotOptions po;
                      po.title = "validation top-1 at IoU 0.25, mean over folds";
                      WriteImageAtomic(o->plot, DrawLinePlot(sum.curves, po));
                    }
                    std::cout << sum.markdown;
                    return 0;
                  }});
}

}  // namespace grasp::app
