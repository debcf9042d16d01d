// A training run and a study as `grasp train` and `grasp study` run them around Train and RunStudy (trainer.h,
// study.h): the config's synthetic scenes written through the caller's writer (grasp::sim is above this library)
// and its added datasets reported through hooks, the hold-out's ids kept in the run folder, and a run's progress
// and result as terminal text. Torch-free; the library prints nothing.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <grasp/core/io_util.h>
#include <grasp/detect/dataset.h>
#include <grasp/detect/net/study.h>
#include <grasp/detect/net/study_slurm.h>
#include <grasp/detect/net/trainer.h>

namespace grasp::net {

// Writes `count` synthetic scenes drawn with `seed` into `dir` (`grasp synth`'s scenes, sim::WriteSynthDataset with
// its default options: the caller passes it in, grasp::sim being above this library).
using SynthWriter = std::function<void(const std::filesystem::path& dir, int count, uint64_t seed)>;

// What a training run or a study needs from its caller and reports to it. Every member may be empty; write_synth
// only when the config asks for no synthetic scene, or its scenes are written already.
struct RunHooks {
  SynthWriter write_synth;
  std::function<void(const std::string& line)> note;             // one line of news, no newline
  std::function<void(const std::vector<Warning>&)> warnings;     // an added dataset's, before its note
  std::function<void(int fold, const TrainProgress&)> progress;  // Train's progress; fold -1: `grasp train`
  TestDetection test;                                            // a study's test frames (StudyHooks::test)
};

// LoadAddedSamples with the config's synthetic scenes in SynthDatasetDir(cfg, dir), written there first when that
// folder holds no scene.json yet (note "generating N synthetic scenes -> DIR"); then, per dataset of the config's
// data.datasets, its warnings and a note "DIR (FORMAT): N training images added (S s to encode)". Throws what
// LoadAddedSamples throws, and std::logic_error when scenes must be written and hooks.write_synth is empty.
AddedSamples PrepareAddedSamples(const TrainConfig& cfg, const std::filesystem::path& dir, const RunHooks& hooks);

// `grasp train`'s run: the training set's options, and the run folder.
struct TrainRunOptions : TrainingSetOptions {
  std::filesystem::path out;  // the run folder (trainer.h)
  bool resume = false;        // continue from its checkpoint (Train's `resume`)
  ParallelOptions parallel;   // this process's rank of a data-parallel run (with Slurm's tasks: WithSlurmTasks)
};
// The training set (AssembleTrainingSet; its InputErrors name the options), the hold-out's ids in out/val_ids.json
// when there is a hold-out (the folder created), the config's added samples (PrepareAddedSamples into `out`)
// appended to the training images, a note "N training images, M validation", then Train into `out`.
TrainResult TrainOnDatasets(const TrainConfig& cfg, const std::vector<Dataset>& datasets, const TrainRunOptions& opt,
                            const RunHooks& hooks);

// "best epoch 12 (validation 87.5 %) -> RUN/best.pt" and a newline (no validation part: no parenthesis); a rank
// other than 0 of a data-parallel run (no best model of its own) says so.
std::string DescribeTrainResult(const TrainResult& r);

// `grasp study`: opt.split checked (SplitOptions::Check), the study folder created, the config's added samples
// prepared in it (PrepareAddedSamples), then RunStudy with the hooks' note and progress.
std::optional<StudyReport> RunStudy(const TrainConfig& cfg, const Dataset& ds, const std::filesystem::path& out,
                                    const StudyOptions& opt, const RunHooks& hooks, int* missing_fold = nullptr);
// What `grasp study` prints of RunStudy's result: the report's Markdown and "-> REPORT.md", or, while fold
// `missing_fold` is not run yet, "fold I not run yet: report waits for every fold"; a newline at the end.
std::string DescribeStudyResult(const std::optional<StudyReport>& r, int missing_fold);

// `grasp study` as a whole: the study (StudyOptions) and where it runs: here (RunStudy above), laid out for a Slurm
// cluster in `out` (WriteSlurmStudy; submitted too with `submit`), or only merged from its folds (MergeStudy).
struct StudyRequest : StudyOptions {
  std::filesystem::path out;      // the study folder
  std::filesystem::path dataset;  // the dataset's folder (written into the Slurm tasks' command line)
  int threads = 0;                // > 0: the training threads instead of the config's train.threads
  bool slurm = false, submit = false, merge = false;
  SlurmOptions cluster;         // with slurm
  std::filesystem::path grasp;  // with slurm: the grasp executable the tasks run
  // Throws InputError naming the options that exclude or need each other (--submit needs --slurm; --merge excludes
  // --slurm, --fold and --resume; --slurm excludes --fold and --resume) and the cluster's (SlurmOptions::Check).
  void Check() const;
};
struct StudyOutcome {
  std::string text;   // for standard output
  int exit_code = 0;  // 1: the merge found folds missing (text names each)
};
StudyOutcome RunStudyRequest(TrainConfig cfg, const Dataset& ds, const StudyRequest& r, const RunHooks& hooks);

// Writes a study summary (SummarizeStudies): the Markdown to `markdown`, and, unless `plot` is empty, its mean
// validation curves as a PNG there. Throws OutputError naming the file that cannot be written.
void WriteStudySummary(const StudySummary& sum, const std::filesystem::path& markdown,
                       const std::filesystem::path& plot);

// A duration in whole seconds: "42s", "3m07s", "1h05m".
std::string FormatDuration(double seconds);
// The line of a finished epoch (p.finished set): "LABELepoch 3/60  loss 1.234  lr 9.87e-04  val@0.25 81.2%  12.3 s
// ETA 11m54s" and a newline (no val@0.25 without a validation part).
std::string FormatEpochLine(const std::string& label, const TrainProgress& p);
// A progress bar of the epoch under way: "LABELepoch 3/60 [#####.....] 17/100  loss 1.234  45.6 img/s  ETA 12m03s".
std::string FormatProgressBar(const std::string& label, const TrainProgress& p);
// A progress hook that hands its text to `write`: per fold (labelled "[fold I] ", fold -1 unlabelled) the line of
// each finished epoch and, with `redraw` (a terminal), the bar redrawn in place at most twice a second, without a
// newline; with `redraw` each text starts with "\r\033[K" (back to the line's start, clear it).
std::function<void(int fold, const TrainProgress&)> ProgressWriter(bool redraw,
                                                                   std::function<void(const std::string&)> write);

}  // namespace grasp::net
