// grasp eval | draw
#include <iostream>

#include "apps/app_util.h"
#include <grasp/detect/eval.h>
#include <grasp/detect/eval_io.h>
#include <grasp/detect/overlay.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/predictions_io.h>

namespace grasp::app {

void AddEval(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts : EvalFilesOptions {
    std::string json;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "eval", "Score top-1 predictions with the Cornell rectangle metric (per fold: mean and sample std)");
  sub->add_option("--dataset", o->dataset, "Dataset folder with the ground truth");
  sub->add_option("--predictions", o->predictions, "Predictions file");
  sub->add_option("--split", o->split_kind, "Make a split on the fly: image or object")
      ->check(CLI::IsMember({"image", "object"}));
  IntOption(sub->add_option("--folds", o->folds, "Folds of the split made on the fly"), NumberRange::Closed(2, 1000));
  SeedOption(sub->add_option("--seed", o->seed, "Seed of the split made on the fly"));
  RealOption(sub->add_option("--val-fraction", o->val_fraction, "Validation share of the split made on the fly"),
             {0, 1, false, true});
  sub->add_option("--split-file", o->split_file, "Split file (from grasp split) to score its test folds");
  IntOption(sub->add_option("--fold", o->fold, "Score only this fold (merge the per-fold reports with --merge)"),
            NumberRange::Closed(0, 1000));
  RealOption(sub->add_option("--thresholds", o->thresholds, "IoU thresholds"), {0, 1, true, false})->delimiter(',');
  sub->add_option("--merge", o->merge, "Merge per-fold JSON reports of one split instead of scoring");
  sub->add_option("--json", o->json, "Write the report as JSON");
  cmds.push_back({sub, [o]() {
                    o->Check();
                    const EvalReport r = o->merge.empty() ? EvaluateFiles(LoadDatasetVerbose(o->dataset), *o)
                                                          : MergeEvalReports(o->merge);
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
                    const Dataset ds = LoadDatasetVerbose(o->dir);
                    const Predictions p = o->pred.empty() ? Predictions{} : LoadPredictions(o->pred);
                    const int n = WriteOverlays(ds, p, o->out, o->ids, o->max_candidates);
                    std::cout << "wrote " << n << " overlays to " << o->out << "\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
