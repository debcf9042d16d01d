// grasp synth | dataset | split | gt
#include <cmath>
#include <iostream>
#include <map>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/calibrate/calibration_io.h>
#include <grasp/core/image_io.h>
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
  struct Opts {
    std::string out;
    int count = 10;
    uint64_t seed = 0;
    int first_id = 5000;
    double opening_mm = 27.5;
    int min_objects = 1, max_objects = 3;
    double tilt_deg = 10;
    std::string depth_format = "tiff";
    std::string calibration;
    double table_z_mm = -50;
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
  RealOption(sub->add_option("--tilt-deg", o->tilt_deg, "Largest camera tilt from straight down"),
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
                    sim::SynthOptions opt;
                    if (!o->calibration.empty()) {
                      const calibrate::HandEyeCalibration cal = calibrate::LoadCalibration(o->calibration);
                      opt.intrinsics = cal.intrinsics;
                      opt.table_from_camera = pipeline::TableFromCamera(cal, o->table_z_mm);
                    }
                    opt.gripper.max_opening_m = o->opening_mm / 1000;
                    opt.min_objects = o->min_objects;
                    opt.max_objects = o->max_objects;
                    opt.camera_tilt_max_deg = o->tilt_deg;
                    opt.depth_format = o->depth_format;
                    const sim::SynthSummary s = sim::WriteSynthDataset(o->out, o->count, o->seed, opt, o->first_id);
                    std::cout << "wrote " << s.scenes << " scenes to " << o->out << ": " << s.objects << " objects ("
                              << s.graspable_objects << " graspable), " << s.positives << " positive and "
                              << s.negatives << " negative rectangles\n";
                    return 0;
                  }});
}

void AddDataset(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string dir, json;
    bool check_images = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("dataset", "Load a dataset and report what it holds and what was skipped");
  sub->add_option("--dataset", o->dir,
                  "Dataset folder (Cornell layout, synthetic scenes, the Cornell supplement, or Jacquard)")
      ->required();
  sub->add_flag("--check-images", o->check_images, "Also decode every colour and depth image");
  sub->add_option("--json", o->json, "Write the per-sample counts as JSON");
  cmds.push_back({sub, [o]() {
                    Dataset ds = LoadDataset(o->dir);
                    PrintWarnings(ds.warnings, 1000);
                    const pipeline::DatasetReport report = pipeline::ReportDataset(ds, o->check_images);
                    for (const std::string& e : report.image_errors) std::cerr << "error: " << e << "\n";
                    const int bad_images = static_cast<int>(report.image_errors.size());
                    std::cout << "dataset " << ds.root.string() << " (" << ds.format << ", depth "
                              << (ds.format == "cornell_supplement" ? std::string("none: RGB only")
                                                                    : ToString(ds.depth_kind))
                              << ")\n"
                              << "  complete samples:   " << ds.samples.size() << "\n"
                              << "  incomplete samples: " << ds.incomplete.size() << "\n"
                              << "  rectangles read:    " << ds.rects_read << "\n"
                              << "  rectangles skipped: " << ds.rects_skipped << "\n"
                              << "  warnings:           " << ds.warnings.size() << "\n";
                    const std::map<int, int>& per_object = report.samples_per_object;
                    std::cout << "  objects:            " << per_object.size()
                              << (per_object.count(-1) ? " (some samples without object id)" : "") << "\n";
                    if (o->check_images)
                      std::cout << "  images decoded:     " << ds.samples.size() - bad_images << " of "
                                << ds.samples.size() << "\n";
                    if (!o->json.empty()) WriteFileAtomic(o->json, pipeline::ToJson(ds, report).dump(1) + "\n");
                    return bad_images ? 2 : 0;
                  }});
}

void AddSplit(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string dir, out, kind = "image";
    int folds = 5;
    uint64_t seed = 0;
    double val = 0.2;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("split", "Make a k-fold split (image- or object-wise) and save it as JSON");
  sub->add_option("--dataset", o->dir, "Dataset folder")->required();
  sub->add_option("--split", o->kind, "image or object")->check(CLI::IsMember({"image", "object"}));
  IntOption(sub->add_option("--folds", o->folds, "Number of folds"), NumberRange::Closed(2, 1000));
  SeedOption(sub->add_option("--seed", o->seed, "Seed of the shuffle"));
  RealOption(sub->add_option("--val-fraction", o->val, "Share of each training part held out for model selection"),
             {0, 1, false, true});
  sub->add_option("--out", o->out, "Split file to write")->required();
  cmds.push_back({sub, [o]() {
                    Dataset ds = LoadDatasetVerbose(o->dir);
                    SplitOptions so;
                    so.kind = SplitKindFromString(o->kind);
                    so.k = o->folds;
                    so.seed = o->seed;
                    so.val_fraction = o->val;
                    const Split s = MakeSplit(ds, so);
                    SaveSplit(o->out, s);
                    for (const Fold& f : s.folds)
                      std::cout << "fold " << f.index << ": test " << f.test.size() << ", train " << f.train.size()
                                << ", val " << f.val.size() << "\n";
                    std::cout << "wrote " << o->out << "\n";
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
                    Dataset ds = LoadDatasetVerbose(o->dir);
                    const Predictions p = GroundTruthPredictions(ds, o->rotate_deg * kPi / 180);
                    SavePredictions(o->out, p);
                    std::cout << "wrote " << p.images.size() << " images to " << o->out << "\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
