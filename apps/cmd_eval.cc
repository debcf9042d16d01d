// grasp eval | draw
#include <iostream>
#include <set>

#include "apps/app_util.h"
#include <grasp/detect/eval.h>
#include <grasp/detect/eval_io.h>
#include <grasp/core/image_io.h>
#include <grasp/detect/overlay.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/detect/split_io.h>

namespace grasp::app {

void AddEval(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string dir, pred, kind, split_file, json;
    int folds = 5;
    uint64_t seed = 0;
    double val = 0.2;
    int fold = -1;
    std::vector<double> thresholds = {0.25, 0.30, 0.35};
    std::vector<std::string> merge;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "eval", "Score top-1 predictions with the Cornell rectangle metric (per fold: mean and sample std)");
  sub->add_option("--dataset", o->dir, "Dataset folder with the ground truth");
  sub->add_option("--predictions", o->pred, "Predictions file");
  sub->add_option("--split", o->kind, "Make a split on the fly: image or object")
      ->check(CLI::IsMember({"image", "object"}));
  IntOption(sub->add_option("--folds", o->folds, "Folds of the split made on the fly"), NumberRange::Closed(2, 1000));
  SeedOption(sub->add_option("--seed", o->seed, "Seed of the split made on the fly"));
  RealOption(sub->add_option("--val-fraction", o->val, "Validation share of the split made on the fly"),
             {0, 1, false, true});
  sub->add_option("--split-file", o->split_file, "Split file (from grasp split) to score its test folds");
  IntOption(sub->add_option("--fold", o->fold, "Score only this fold (merge the per-fold reports with --merge)"),
            NumberRange::Closed(0, 1000));
  RealOption(sub->add_option("--thresholds", o->thresholds, "IoU thresholds"), {0, 1, true, false})->delimiter(',');
  sub->add_option("--merge", o->merge, "Merge per-fold JSON reports of one split instead of scoring");
  sub->add_option("--json", o->json, "Write the report as JSON");
  cmds.push_back({sub, [o]() {
                    EvalReport r;
                    if (!o->merge.empty()) {
                      if (!o->dir.empty() || !o->pred.empty())
                        throw InputError("--merge combines reports; do not give --dataset or --predictions with it");
                      std::vector<std::filesystem::path> paths(o->merge.begin(), o->merge.end());
                      r = MergeEvalReports(paths);
                    } else {
                      if (o->dir.empty()) throw InputError("--dataset is required (or use --merge)");
                      if (o->pred.empty()) throw InputError("--predictions is required (or use --merge)");
                      Dataset ds = LoadDatasetVerbose(o->dir);
                      const Predictions p = LoadPredictions(o->pred);
                      Split split;
                      EvalOptions eo;
                      eo.thresholds = o->thresholds;
                      if (!o->split_file.empty()) {
                        split = LoadSplit(o->split_file);
                        if (!o->kind.empty() && SplitKindFromString(o->kind) != split.kind)
                          throw InputError("--split " + o->kind + " contradicts " + o->split_file + " (a " +
                                           ToString(split.kind) + "-wise split)");
                        eo.split = &split;
                      } else if (!o->kind.empty()) {
                        SplitOptions so;
                        so.kind = SplitKindFromString(o->kind);
                        so.k = o->folds;
                        so.seed = o->seed;
                        so.val_fraction = o->val;
                        split = MakeSplit(ds, so);
                        eo.split = &split;
                      }
                      if (o->fold >= 0) eo.only_fold = o->fold;
                      r = Evaluate(ds, p, eo);
                    }
                    PrintWarnings(r.warnings);
                    std::cout << FormatEvalTable(r);
                    if (!o->json.empty()) SaveEvalReport(o->json, r);
                    return 0;
                  }});
}

void AddDraw(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string dir, pred, out;
    std::vector<std::string> ids;
    int max_candidates = 10;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("draw", "Draw ground truth and predictions on the colour images");
  sub->add_option("--dataset", o->dir, "Dataset folder")->required();
  sub->add_option("--predictions", o->pred, "Predictions file (optional: ground truth only without it)");
  sub->add_option("--out-dir", o->out, "Folder for <id>_overlay.png")->required();
  sub->add_option("--ids", o->ids, "Only these image ids");
  IntOption(sub->add_option("--max-candidates", o->max_candidates, "Predictions drawn per image"),
            NumberRange::Closed(1, 1000));
  cmds.push_back({sub, [o]() {
                    Dataset ds = LoadDatasetVerbose(o->dir);
                    Predictions p;
                    if (!o->pred.empty()) p = LoadPredictions(o->pred);
                    const std::set<std::string> only(o->ids.begin(), o->ids.end());
                    int n = 0;
                    for (const Sample& s : ds.samples) {
                      if (!only.empty() && !only.count(s.id)) continue;
                      std::vector<GraspRect> preds;
                      if (const ImagePredictions* ip = p.Find(s.id))
                        for (const auto& g : ip->grasps)
                          if (static_cast<int>(preds.size()) < o->max_candidates) preds.push_back(g.rect);
                      const cv::Mat img = DrawOverlay(ReadColor(s.rgb_path), s.positives, preds);
                      WriteImageAtomic(std::filesystem::path(o->out) / (s.id + "_overlay.png"), img);
                      ++n;
                    }
                    std::cout << "wrote " << n << " overlays to " << o->out << "\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
