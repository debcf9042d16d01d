// grasp synth | dataset | split | gt
#include <iostream>
#include <optional>

#include "apps/app_util.h"
#include <grasp/core/math.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/detect/split.h>
#include <grasp/detect/split_io.h>
#include <grasp/pipeline/dataset_report.h>
#include <grasp/pipeline/dataset_report_io.h>
#include <grasp/pipeline/plan.h>
#include <grasp/sim/synth.h>

namespace grasp::app {

void AddSynth(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts : sim::SynthOptions {
    std::string out, calibration;
    int count = 10, first_id = 5000;
    uint64_t seed = 0;
    double opening_mm = 27.5, table_z_mm = -50;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("synth", "Render synthetic tabletop RGB-D scenes with exact grasp labels");
  sub->add_option("--out", o->out, "Output folder (Cornell layout plus scene.json)")->required();
  IntOption(sub->add_option("--count", o->count, "Number of scenes"), NumberRange::Closed(1, 4965));
  SeedOption(sub->add_option("--seed", o->seed, "Random seed"));
  IntOption(sub->add_option("--first-id", o->first_id, "Id of the first scene (pcdXXXX; Cornell uses 0000-1034)"),
            NumberRange::Closed(0, 9999));
  RealOption(
      sub->add_option("--gripper-opening-mm", o->opening_mm, "Gripper's maximum opening (Dobot Magician kit: 27.5)"),
      NumberRange::Positive(500));
  IntOption(sub->add_option("--min-objects", o->min_objects, "Fewest objects per scene"), NumberRange::Closed(1, 8));
  IntOption(sub->add_option("--max-objects", o->max_objects, "Most objects per scene"), NumberRange::Closed(1, 8));
  RealOption(sub->add_option("--tilt-deg", o->camera_tilt_max_deg, "Largest camera tilt from straight down"),
             NumberRange::Closed(0, 80));
  sub->add_option("--depth-format", o->depth_format, "tiff (float32 metres) or png (16-bit millimetres)")
      ->check(CLI::IsMember({"tiff", "png"}));
  sub->add_option("--calibration", o->calibration,
                  "See every scene from this eye-to-hand calibration's camera (its pose and intrinsics) over the "
                  "arm's table");
  RealOption(
      sub->add_option("--table-z-mm", o->table_z_mm,
                      "With --calibration: the table's height in the arm's base frame (unless the calibration has a "
                      "table plane)"),
      NumberRange::Any(1e4));
  cmds.push_back({sub, [o]() {
                    if (!o->calibration.empty()) pipeline::SeeFromCalibration(o->calibration, o->table_z_mm, o.get());
                    o->gripper.max_opening_m = o->opening_mm / 1000;
                    const sim::SynthSummary s = sim::WriteSynthDataset(o->out, o->count, o->seed, *o, o->first_id);
                    std::cout << "wrote " << s.scenes << " scenes to " << o->out << ": " << s.Describe() << "\n";
                    return 0;
                  }});
}

void AddDataset(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string dir, json, resized;
    bool check_images = false;
    double resize = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("dataset", "Load a dataset and report what it holds and what was skipped");
  sub->add_option("--dataset", o->dir,
                  "Dataset folder (Cornell layout, synthetic scenes, the Cornell supplement, or Jacquard)")
      ->required();
  sub->add_flag("--check-images", o->check_images, "Also decode every colour and depth image");
  sub->add_option("--json", o->json, "Write the per-sample counts as JSON");
  RealOption(sub->add_option("--resize", o->resize,
                             "Also write a copy of the (Cornell-layout) dataset with every frame and rectangle "
                             "resized by this factor to --out (scale studies; docs/detection.md)"),
             NumberRange::Closed(0.1, 10));
  sub->add_option("--out", o->resized, "With --resize: the folder of the resized copy");
  cmds.push_back({sub, [o]() {
                    if ((o->resize > 0) != !o->resized.empty()) throw InputError("--resize and --out go together");
                    Dataset ds = LoadDataset(o->dir);
                    PrintWarnings(ds.warnings, 1000);
                    const pipeline::DatasetReport report = pipeline::ReportDataset(ds, o->check_images);
                    for (const std::string& e : report.image_errors) std::cerr << "error: " << e << "\n";
                    const size_t failed = report.image_errors.size();
                    std::cout << FormatDatasetCounts(ds, report.samples_per_object, o->check_images, failed);
                    if (!o->json.empty()) WriteFileAtomic(o->json, pipeline::ToJson(ds, report).dump(1) + "\n");
                    if (o->resize > 0)
                      std::cout << "wrote " << WriteResizedDataset(ds, o->resize, o->resized) << " samples resized by "
                                << o->resize << " to " << o->resized << "\n";
                    return failed ? 2 : 0;
                  }});
}

void AddSplit(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts : SplitOptions {
    std::string dir, out, split = "image";
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("split", "Make a k-fold split (image- or object-wise) and save it as JSON");
  sub->add_option("--dataset", o->dir, "Dataset folder")->required();
  sub->add_option("--split", o->split, "image or object")->check(CLI::IsMember({"image", "object"}));
  IntOption(sub->add_option("--folds", o->k, "Number of folds"), NumberRange::Closed(2, 1000));
  SeedOption(sub->add_option("--seed", o->seed, "Seed of the shuffle"));
  RealOption(
      sub->add_option("--val-fraction", o->val_fraction, "Share of each training part held out for model selection"),
      {0, 1, false, true});
  sub->add_option("--out", o->out, "Split file to write")->required();
  cmds.push_back({sub, [o]() {
                    o->kind = SplitKindFromString(o->split);
                    const Split s = MakeSplit(LoadDatasetVerbose(o->dir), *o);
                    SaveSplit(o->out, s);
                    std::cout << FormatFoldSizes(s) << "wrote " << o->out << "\n";
                    return 0;
                  }});
}

void AddGroundTruth(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string dir, out;
    double rotate_deg = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("gt", "Write a dataset's positive rectangles as a predictions file");
  sub->add_option("--dataset", o->dir, "Dataset folder")->required();
  RealOption(sub->add_option("--rotate", o->rotate_deg, "Turn every rectangle about its centre by this many degrees"),
             NumberRange::Closed(-360, 360));
  sub->add_option("--out", o->out, "Predictions file to write")->required();
  cmds.push_back({sub, [o]() {
                    const Predictions p = GroundTruthPredictions(LoadDatasetVerbose(o->dir), o->rotate_deg * kPi / 180);
                    SavePredictions(o->out, p);
                    std::cout << "wrote " << p.images.size() << " images to " << o->out << "\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
