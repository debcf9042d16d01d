// grasp train | model | study | study-report | bench detect, and the REM model's side of grasp detect: options, library calls
// (detect/net's training_run.h, study.h and inference.h), printing. Compiled only with GRASP_WITH_TORCH
// (cmd_net_off.cc stands in otherwise); the rest of apps/ reaches the model through app_util.h.
#include <iostream>

#include <unistd.h>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/bench/bench_detection.h>
#include <grasp/bench/bench_detection_io.h>
#include <grasp/core/frame_folder.h>
#include <grasp/pipeline/detect_frame.h>
#include <grasp/pipeline/detect_request.h>
#include <grasp/detect/net/bench.h>
#include <grasp/detect/net/bench_io.h>
#include <grasp/detect/net/config_io.h>
#include <grasp/detect/net/inference.h>
#include <grasp/detect/net/trainer_io.h>
#include <grasp/detect/net/training_run.h>
#include <grasp/sim/synth.h>

namespace grasp::app {

// A run's news and warnings on stderr, its progress too (a bar redrawn on a terminal), grasp::sim's scenes.
static net::RunHooks Hooks() {
  net::RunHooks h;
  h.write_synth = [](const std::filesystem::path& d, int n, uint64_t seed) { sim::WriteSynthDataset(d, n, seed, {}); };
  h.note = [](const std::string& line) { std::cerr << line << "\n"; };
  h.warnings = [](const std::vector<Warning>& w) { PrintWarnings(w, 5); };
  h.progress = net::ProgressWriter(isatty(2), [](const std::string& text) { std::cerr << text; });
  // A study's test frames through the chain `grasp detect` runs, with its defaults (pipeline/detect_frame.h).
  h.test.candidates = pipeline::FrameDetectOptions{}.detector_candidates;
  h.test.predict = [](const net::FrameFn& detect, const Dataset& ds, const std::vector<std::string>& ids) {
    const std::optional<pipeline::FrameCamera> geometry = pipeline::DatasetGeometry(ds);
    Predictions p;
    for (const std::string& id : ids)
      p.images.push_back(pipeline::DetectSample(detect, *ds.Find(id), geometry, pipeline::FrameDetectOptions{}, 0.25));
    return p;
  };
  return h;
}

pipeline::ModelDetectors NetworkDetectors() {
  return {true,
          [](const std::string& model, double threshold, double* px_per_m, int max_candidates, std::string* note) {
            return net::FrameDetectorFromModel(model, threshold, max_candidates, px_per_m, note);
          }};
}

void AddTrain(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts : net::TrainRunOptions {
    std::string config, val_by = "image";
    std::vector<std::string> datasets;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("train", "Train the REM detector (config file, checkpoints, resume, validation)");
  sub->add_option("--config", o->config, "Training config (grasp-train/1 JSON)")->required();
  sub->add_option("--dataset", o->datasets, "Cornell-layout dataset folder(s)")->required();
  sub->add_option("--split", o->split_file,
                  "Split file (grasp split): train on a fold's train part, select on its val");
  IntOption(sub->add_option("--fold", o->fold, "Fold of --split"), NumberRange::Closed(0, 1000));
  sub->add_option("--out", o->out, "Run folder")->required();
  sub->add_flag("--resume", o->resume, "Continue from the run folder's checkpoint");
  RealOption(sub->add_option("--val-fraction", o->val_fraction,
                             "Without --split: share of the (first) dataset's samples held out to choose the epoch"),
             NumberRange::Closed(0, 0.9));
  SeedOption(sub->add_option("--val-seed", o->val_seed, "Seed of that hold-out"));
  sub->add_option("--val-by", o->val_by, "Hold out images (image) or whole objects (object)")
      ->check(CLI::IsMember({"image", "object"}));
  IntOption(sub->add_option("--world-size", o->parallel.world_size,
                            "Processes of a data-parallel run (docs/studies.md; default: Slurm's tasks, else 1)"),
            NumberRange::Closed(1, 4096));
  IntOption(sub->add_option("--rank", o->parallel.rank, "This process's rank (0: writes the run folder)"),
            NumberRange::Closed(0, 4095));
  sub->add_option("--rendezvous", o->parallel.rendezvous, "Where the processes meet: a shared file, or HOST:PORT");
  sub->add_flag("--local-batch-norm", o->parallel.local_batch_norm,
                "BatchNorm over each process's images, not synchronised (faster; docs/studies.md)");
  cmds.push_back({sub, [o]() {
                    o->parallel = o->parallel.WithSlurmTasks();
                    const net::TrainConfig cfg = net::LoadTrainConfig(o->config);
                    std::vector<Dataset> datasets;
                    for (const std::string& d : o->datasets) datasets.push_back(LoadDatasetVerbose(d));
                    o->val_by_object = o->val_by == "object";
                    std::cout << net::DescribeTrainResult(net::TrainOnDatasets(cfg, datasets, *o, Hooks()));
                    return 0;
                  }});
}

void AddModel(CLI::App& app, std::vector<Command>& cmds) {
  auto o = std::make_shared<net::ModelFileOptions>();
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
                    o->Check();
                    const net::ModelMeta meta = net::InspectModel(*o);
                    if (o->set_scale > 0) std::cerr << "wrote " << o->out << "\n";
                    std::cout << net::DescribeModelMeta(meta);
                    return 0;
                  }});
}

void AddStudy(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts : net::StudyRequest {
    std::string config, kind = "image";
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
  IntOption(sub->add_option("--k", o->split.k, "Folds"), NumberRange::Closed(2, 20));
  SeedOption(sub->add_option("--seed", o->split.seed, "Split seed"));
  RealOption(
      sub->add_option("--val-fraction", o->split.val_fraction, "Of each training part, held out for model selection"),
      {0, 1, false, true});
  IntOption(sub->add_option("--fold", o->only_fold,
                            "Run only this fold (spread folds over machines; the report is written once "
                            "every fold's predictions are in the study folder)"),
            NumberRange::Closed(0, 1000));
  sub->add_option("--title", o->title, "Title of the report (default: the config's variant)");
  sub->add_option("--out", o->out, "Study folder")->required();
  sub->add_flag("--resume", o->resume, "Continue interrupted folds from their checkpoints");
  IntOption(sub->add_option("--threads", o->threads, "Training threads (default: the config's train.threads)"),
            NumberRange::Closed(1, 1024));
  sub->add_flag("--merge", o->merge, "Only join the folds' test predictions into the report, naming missing folds");
  sub->add_flag("--slurm", o->slurm,
                "Lay the study out in --out for a Slurm cluster: a job array, one fold a task, and a merge job "
                "after it (docs/studies.md)");
  sub->add_flag("--submit", o->submit, "With --slurm: submit them (sbatch)");
  IntOption(sub->add_option("--cpus-per-task", o->cluster.cpus_per_task, "With --slurm: CPUs (threads) of a fold"),
            NumberRange::Closed(1, 1024));
  IntOption(sub->add_option("--mem-mb", o->cluster.mem_mb, "With --slurm: memory of a fold's task (MB)"),
            NumberRange::Closed(64, 1e7));
  sub->add_option("--time", o->cluster.time, "With --slurm: time limit of a fold's task ([d-]h:mm:ss)");
  sub->add_option("--partition", o->cluster.partition, "With --slurm: partition (default: the cluster's)");
  cmds.push_back({sub, [o]() {
                    o->split.kind = SplitKindFromString(o->kind);
                    o->grasp = ThisExecutable().parent_path() / "grasp";
                    const net::TrainConfig cfg = net::LoadTrainConfig(o->config);
                    const net::StudyOutcome r = net::RunStudyRequest(cfg, LoadDatasetVerbose(o->dataset), *o, Hooks());
                    std::cout << r.text;
                    return r.exit_code;
                  }});
}

void AddStudyReport(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::vector<std::filesystem::path> studies;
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
                    const net::StudySummary sum = net::SummarizeStudies(o->studies);
                    for (const std::string& n : sum.notes) std::cerr << "note: " << n << "\n";
                    net::WriteStudySummary(sum, o->out, o->plot);
                    std::cout << sum.markdown;
                    return 0;
                  }});
}

// grasp bench detect: the detector's latency at batch 1 on this machine's cores (detect/net/bench.h measures).
void AddBenchDetect(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts : net::BenchDetectOptions {
    std::string out, rgb, depth, camera;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  o->model = ShippedDataDir() / "models" / "rem" / "model.pt";
  CLI::App* sub = bench.add_subcommand(
      "detect", "Latency at batch 1 (median of --runs after warm-up), FLOPs and GFLOP/s of the detector networks");
  IntOption(sub->add_option("--runs", o->runs, "Timed forward passes"), NumberRange::Closed(30, 10000));
  IntOption(sub->add_option("--size", o->size, "Input size in pixels (square)"), NumberRange::Closed(64, 1024));
  IntOption(sub->add_option("--threads", o->threads, "Intra-op threads (OMP_NUM_THREADS=2 on the target machine)"),
            NumberRange::Closed(1, 1024));
  IntOption(sub->add_option("--rem-channels", o->rem_channels, "REM width of the full networks"),
            NumberRange::Closed(8, 65536));
  sub->add_flag("--json", o->json, "Print JSON (the default prints it too)");
  sub->add_option("--out", o->out, "Also write the JSON here");
  sub->add_option("--model", o->model, "The shipped model measured under \"shipped\"");
  RealOption(sub->add_option("--sweep-widths", o->sweep_widths,
                             "Also time the shipped model's network (untrained weights) at these width multipliers..."),
             NumberRange::Closed(0.05, 2))
      ->delimiter(',');
  IntOption(
      sub->add_option("--sweep-sizes", o->sweep_sizes, "...and these input sizes (multiples of 32; default --size)"),
      NumberRange::Closed(64, 1024))
      ->delimiter(',');
  sub->add_option("--rgb", o->rgb,
                  "Whole-detection mode (with --depth and --camera): the chain of grasp detect on this real frame "
                  "against the forward pass alone, with and without the camera (docs/detection.md)");
  sub->add_option("--depth", o->depth, "Whole-detection mode: the frame's depth image");
  sub->add_option("--camera", o->camera, "Whole-detection mode: the frame's camera file");
  cmds.push_back(
      {sub, [o]() {
         if (!o->rgb.empty() || !o->depth.empty() || !o->camera.empty()) {
           if (o->rgb.empty() || o->depth.empty() || o->camera.empty())
             throw InputError("--rgb, --depth and --camera go together (whole-detection mode)");
           const Frame f = LoadFrame({std::filesystem::path(o->rgb).stem().string(), o->depth, o->rgb, {}, o->camera});
           pipeline::FrameDetectOptions chain;
           const pipeline::FrameDetector detect = net::FrameDetectorFromModel(
               o->model, chain.detector_threshold, chain.detector_candidates, &chain.model_px_per_m);
           bench::DetectionBenchOptions bo;
           bo.runs = o->runs;
           Emit(bench::ToJson(bench::BenchDetection(detect, f.bgr, f.depth.depth_m,
                                                    {f.camera.intrinsics, f.camera.depth_kind}, chain, bo, o->rgb),
                              bo),
                o->out, 1);
           return 0;
         }
         for (int s : o->sweep_sizes)
           if (s % 32 != 0) throw InputError("--sweep-sizes: " + std::to_string(s) + " is not a multiple of 32");
         Emit(net::BenchDetect(*o), o->out, 1);
         return 0;
       }});
}

}  // namespace grasp::app
