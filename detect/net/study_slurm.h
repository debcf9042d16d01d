// A k-fold study laid out for a Slurm cluster (`grasp study ... --slurm DIR`): the split and the configuration are
// written into the study folder once, then a job-array script runs one fold a task (each writing only its own
// fold_K/), a second script merges the folds into the report once the array has ended (whatever became of its
// tasks), and submit.sh submits both, the merge depending on the array. The tasks and the merge run the same
// `grasp study` command line a single machine runs (`--fold K`, `--merge`), so a fold re-runs alone with
// `sbatch --array=K DIR/folds.sbatch` and the report is the one a single-machine study writes. Torch-free.
//
// Study folder, besides what study.h lists: config.json (the config, its paths made absolute, train.threads as
// the tasks run it), folds.sbatch, merge.sbatch, submit.sh, slurm/ (each task's and the merge's log).
#pragma once

#include <filesystem>
#include <string>

#include <grasp/detect/dataset.h>
#include <grasp/detect/net/trainer.h>
#include <grasp/detect/split.h>

namespace grasp::net {

// What each task asks of the scheduler. The defaults fit one fold of the shipped configs (docs/studies.md says
// what a fold was measured to need).
struct SlurmOptions {
  int cpus_per_task = 2;          // OMP threads of the fold's training (SLURM_CPUS_PER_TASK in the task)
  int mem_mb = 4096;              // --mem of a fold's task
  std::string time = "02:00:00";  // --time of a fold's task ([days-]hours:minutes:seconds)
  std::string partition;          // empty: the cluster's default partition
  // Throws InputError naming the option (--cpus-per-task, --mem-mb, --time, --partition).
  void Check() const;
};

// The study every task runs.
struct SlurmStudyJob {
  std::filesystem::path grasp;    // the grasp executable the tasks run (made absolute)
  std::filesystem::path dataset;  // the study's dataset folder (made absolute)
  SplitOptions split;
  std::string title;  // of the report; empty: the config's variant
};

struct SlurmStudy {
  std::filesystem::path dir, folds_script, merge_script, submit_script;
  int folds = 0;
};

// Writes the study folder `dir` for `job` (split.json as RunStudy writes it, InputError when the folder holds a
// different split; config.json; the scripts). Paths with a newline or a quote are refused (InputError): they cannot
// be written into a job script safely.
SlurmStudy WriteSlurmStudy(const TrainConfig& cfg, const Dataset& ds, const SlurmStudyJob& job, const SlurmOptions& opt,
                           const std::filesystem::path& dir);

// Submits the study (the folds' array, then the merge after it): returns the two job ids. Throws
// std::runtime_error with sbatch's own message (or "sbatch not found ...") when a submission fails.
struct SlurmSubmission {
  std::string folds_job, merge_job;
};
SlurmSubmission SubmitSlurmStudy(const SlurmStudy& s);

}  // namespace grasp::net
