#include <grasp/detect/net/training_run.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <grasp/core/image_io.h>
#include <grasp/core/plot.h>
#include <grasp/detect/net/trainer_io.h>

namespace grasp::net {

namespace fs = std::filesystem;

AddedSamples PrepareAddedSamples(const TrainConfig& cfg, const fs::path& dir, const RunHooks& hooks) {
  const fs::path synth = SynthDatasetDir(cfg, dir);
  if (cfg.synth_count > 0 && !fs::exists(synth / "scene.json")) {
    if (hooks.note)
      hooks.note("generating " + std::to_string(cfg.synth_count) + " synthetic scenes -> " + synth.string());
    if (!hooks.write_synth) throw std::logic_error("PrepareAddedSamples: synthetic scenes to write and no writer");
    hooks.write_synth(synth, cfg.synth_count, cfg.synth_seed);
  }
  AddedSamples a = LoadAddedSamples(cfg, synth);
  for (const AddedDataset& d : a.datasets) {
    if (hooks.warnings) hooks.warnings(d.warnings);
    std::ostringstream line;
    line << d.dir.string() << " (" << d.format << "): " << d.images << " training images added (" << std::fixed
         << std::setprecision(1) << d.encode_seconds << " s to encode)";
    if (hooks.note) hooks.note(line.str());
  }
  return a;
}

TrainResult TrainOnDatasets(const TrainConfig& cfg, const std::vector<Dataset>& datasets, const TrainRunOptions& opt,
                            const RunHooks& hooks) {
  const fs::path& out = opt.out;
  const ParallelOptions& par = opt.parallel;
  par.Check();
  TrainingSet set = AssembleTrainingSet(cfg, datasets, opt);
  if (!set.val_ids.empty() && par.rank == 0) {
    CreateOutputFolder(out);
    SaveHoldOutIds(out / "val_ids.json", set.val_ids);
  }
  // In a data-parallel run rank 0 writes the config's synthetic scenes; the others wait for them (the index,
  // scene.json, is written last).
  RunHooks h = hooks;
  if (par.rank > 0)
    h.write_synth = [par](const fs::path& dir, int, uint64_t) {
      for (double waited = 0; !fs::exists(dir / "scene.json"); waited += 0.5) {
        if (waited > par.timeout_s)
          throw std::runtime_error("rank " + std::to_string(par.rank) +
                                   ": rank 0's synthetic scenes did not appear in " + dir.string());
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
      }
    };
  const std::vector<TrainSample> added = PrepareAddedSamples(cfg, out, h).samples;
  set.train.insert(set.train.end(), added.begin(), added.end());
  if (hooks.note)
    hooks.note(std::to_string(set.train.size()) + " training images, " + std::to_string(set.val.size()) +
               " validation");
  std::function<void(const TrainProgress&)> progress;
  if (hooks.progress) progress = [&hooks](const TrainProgress& p) { hooks.progress(-1, p); };
  return Train(cfg, set.train, set.val, out, opt.resume, progress, par);
}

std::string DescribeTrainResult(const TrainResult& r) {
  if (r.best_model.empty()) return "trained (not rank 0: rank 0 writes the run folder)\n";
  std::ostringstream o;
  o << "best epoch " << r.best_epoch;
  if (r.best_val_accuracy >= 0) o << " (validation " << 100 * r.best_val_accuracy << " %)";
  o << " -> " << r.best_model.string() << "\n";
  return o.str();
}

std::optional<StudyReport> RunStudy(const TrainConfig& cfg, const Dataset& ds, const fs::path& out,
                                    const StudyOptions& opt, const RunHooks& hooks, int* missing_fold) {
  opt.split.Check();
  CreateOutputFolder(out);
  const AddedSamples added = PrepareAddedSamples(cfg, out, hooks);
  return RunStudy(cfg, ds, added, out, opt, StudyHooks{hooks.note, hooks.progress, hooks.test}, missing_fold);
}

std::string DescribeStudyResult(const std::optional<StudyReport>& r, int missing_fold) {
  if (!r) return "fold " + std::to_string(missing_fold) + " not run yet: report waits for every fold\n";
  return r->markdown + "-> " + r->markdown_path.string() + "\n";
}

void StudyRequest::Check() const {
  split.Check();
  if (submit && !slurm) throw InputError("--submit needs --slurm");
  if (merge && (slurm || only_fold >= 0 || resume)) throw InputError("--merge excludes --slurm, --fold and --resume");
  if (slurm && (only_fold >= 0 || resume))
    throw InputError(
        "--slurm excludes --fold and --resume (each task runs its fold; re-run one with sbatch --array=K)");
  if (slurm) cluster.Check();
}

StudyOutcome RunStudyRequest(TrainConfig cfg, const Dataset& ds, const StudyRequest& r, const RunHooks& hooks) {
  r.Check();
  if (r.threads > 0) cfg.train.threads = r.threads;
  StudyOutcome out;
  if (r.merge) {
    const StudyMerge m = MergeStudy(cfg, ds, r.out, r);
    if (m.report) {
      out.text = DescribeStudyResult(m.report, -1);
      return out;
    }
    out.text = "no report: " + std::to_string(m.missing.size()) + " of " + std::to_string(r.split.k) +
               " folds have no test predictions\n";
    for (const std::string& line : m.missing) out.text += "  " + line + "\n";
    out.exit_code = 1;
    return out;
  }
  if (r.slurm) {
    const SlurmStudy s = WriteSlurmStudy(cfg, ds, {r.grasp, r.dataset, r.split, r.title}, r.cluster, r.out);
    out.text = "study laid out for Slurm in " + s.dir.string() + ": " + std::to_string(s.folds) +
               " folds as a job array (" + s.folds_script.string() + "), then the merge (" + s.merge_script.string() +
               ")\n";
    if (!r.submit) return {out.text + "submit both with: bash " + s.submit_script.string() + "\n", 0};
    const SlurmSubmission sub = SubmitSlurmStudy(s);
    out.text += "submitted: folds job " + sub.folds_job + ", merge job " + sub.merge_job + " after it\n";
    return out;
  }
  int missing = -1;
  const std::optional<StudyReport> rep = RunStudy(cfg, ds, r.out, r, hooks, &missing);
  out.text = DescribeStudyResult(rep, missing);
  return out;
}

void WriteStudySummary(const StudySummary& sum, const fs::path& markdown, const fs::path& plot) {
  WriteFileAtomic(markdown, sum.markdown);
  if (plot.empty()) return;
  PlotOptions po;
  po.title = "validation top-1 at IoU 0.25, mean over folds";
  WriteImageAtomic(plot, DrawLinePlot(sum.curves, po));
}

std::string FormatDuration(double seconds) {
  std::ostringstream o;
  const long t = static_cast<long>(seconds);
  if (t >= 3600)
    o << t / 3600 << "h" << std::setw(2) << std::setfill('0') << (t % 3600) / 60 << "m";
  else if (t >= 60)
    o << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else
    o << t << "s";
  return o.str();
}

std::string FormatEpochLine(const std::string& label, const TrainProgress& p) {
  const EpochLog& e = *p.finished;
  std::ostringstream o;
  o << label << "epoch " << e.epoch << "/" << p.epochs << "  loss " << std::fixed << std::setprecision(3) << e.loss
    << "  lr " << std::scientific << std::setprecision(2) << e.lr << std::fixed;
  if (e.val_accuracy[0] >= 0) o << "  val@0.25 " << std::setprecision(1) << 100 * e.val_accuracy[0] << "%";
  o << "  " << std::setprecision(1) << e.seconds << " s  ETA " << FormatDuration(p.eta_s) << "\n";
  return o.str();
}

std::string FormatProgressBar(const std::string& label, const TrainProgress& p) {
  const int width = 30, done = width * p.step / std::max(1, p.steps);
  std::ostringstream o;
  o << label << "epoch " << p.epoch << "/" << p.epochs << " [" << std::string(done, '#')
    << std::string(width - done, '.') << "] " << p.step << "/" << p.steps << "  loss " << std::fixed
    << std::setprecision(3) << p.loss << "  " << std::setprecision(1) << p.images_per_s << " img/s  ETA "
    << FormatDuration(p.eta_s);
  return o.str();
}

std::function<void(int fold, const TrainProgress&)> ProgressWriter(bool redraw,
                                                                   std::function<void(const std::string&)> write) {
  // The time of each fold's last redraw (none yet: the epoch of the clock, so the first one is drawn).
  auto last = std::make_shared<std::map<int, std::chrono::steady_clock::time_point>>();
  return [=](int fold, const TrainProgress& p) {
    const std::string label = fold < 0 ? "" : "[fold " + std::to_string(fold) + "] ";
    const std::string clear = "\r\033[K";
    if (p.finished) {
      write((redraw ? clear : "") + FormatEpochLine(label, p));
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point& at = (*last)[fold];
    if (!redraw || now - at < std::chrono::milliseconds(500)) return;
    at = now;
    write(clear + FormatProgressBar(label, p));
  };
}

}  // namespace grasp::net
