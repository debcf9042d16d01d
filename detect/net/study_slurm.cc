#include <grasp/detect/net/study_slurm.h>

#include <array>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <sys/wait.h>

#include <grasp/core/io_util.h>
#include <grasp/detect/net/study.h>
#include <grasp/detect/net/study_slurm_io.h>

namespace grasp::net {

namespace fs = std::filesystem;

void SlurmOptions::Check() const {
  if (cpus_per_task < 1 || cpus_per_task > 1024)
    throw InputError("--cpus-per-task: must be 1 to 1024, got " + std::to_string(cpus_per_task));
  if (mem_mb < 64) throw InputError("--mem-mb: must be at least 64, got " + std::to_string(mem_mb));
  // Slurm's time formats: minutes, minutes:seconds, hours:minutes:seconds, days-hours[:minutes[:seconds]].
  static const std::regex kTime(R"(\d+|\d+:\d{1,2}|\d+:\d{1,2}:\d{1,2}|\d+-\d+(:\d{1,2}(:\d{1,2})?)?)");
  if (!std::regex_match(time, kTime))
    throw InputError("--time: not a Slurm time limit (minutes, h:mm:ss or days-h:mm:ss), got \"" + time + "\"");
  static const std::regex kName(R"([A-Za-z0-9_.,-]*)");
  if (!std::regex_match(partition, kName))
    throw InputError("--partition: not a partition name (letters, digits, _ . , -), got \"" + partition + "\"");
}

namespace {

// A path or text as one shell word.
std::string Quoted(const std::string& s, const std::string& what) {
  if (s.find_first_of("'\n\r") != std::string::npos)
    throw InputError(what + ": a quote or a newline in \"" + s + "\" cannot go into a job script");
  return "'" + s + "'";
}

// The shortest text that reads back as exactly `v`.
std::string Exact(double v) {
  for (int digits = 6;; ++digits) {
    std::ostringstream o;
    o << std::setprecision(digits) << v;
    if (std::stod(o.str()) == v || digits >= std::numeric_limits<double>::max_digits10) return o.str();
  }
}

std::string Header(const std::string& name, const std::string& extra, int cpus, int mem_mb, const std::string& time,
                   const std::string& partition, const std::string& log) {
  std::ostringstream o;
  o << "#SBATCH --job-name=" << name << "\n"
    << extra << "#SBATCH --cpus-per-task=" << cpus << "\n"
    << "#SBATCH --mem=" << mem_mb << "M\n#SBATCH --time=" << time << "\n";
  if (!partition.empty()) o << "#SBATCH --partition=" << partition << "\n";
  o << "#SBATCH --output=slurm/" << log << "\n";
  return o.str();
}

void WriteScript(const fs::path& p, const std::string& text) {
  WriteFileAtomic(p, text);
  fs::permissions(p, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
}

}  // namespace

SlurmStudy WriteSlurmStudy(const TrainConfig& cfg_in, const Dataset& ds, const SlurmStudyJob& job,
                           const SlurmOptions& opt, const fs::path& dir_in) {
  opt.Check();
  job.split.Check();
  cfg_in.Check();
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  const std::string grasp = Quoted(fs::absolute(job.grasp).lexically_normal().string(), "the grasp executable");
  const std::string dataset = Quoted(fs::absolute(job.dataset).lexically_normal().string(), "--dataset");
  const std::string qdir = Quoted(dir.string(), "--slurm");
  const std::string title = job.title.empty() ? "" : " --title " + Quoted(job.title, "--title");
  const Split split = StudySplit(ds, job.split, dir);
  CreateOutputFolder(dir / "slurm");
  // The config as every task runs it: paths that were relative to the config's folder made absolute, and the
  // training threads those the scheduler gives a task.
  TrainConfig cfg = cfg_in;
  if (!cfg.train.init.empty()) cfg.train.init = cfg.Resolve(cfg.train.init).string();
  for (ExtraDataset& d : cfg.datasets) d.path = cfg.Resolve(d.path).string();
  cfg.train.threads = opt.cpus_per_task;
  SaveStudyConfig(dir / "config.json", cfg);

  SlurmStudy s;
  s.dir = dir, s.folds = static_cast<int>(split.folds.size());
  s.folds_script = dir / "folds.sbatch", s.merge_script = dir / "merge.sbatch", s.submit_script = dir / "submit.sh";
  const std::string study = grasp + " study --config " + qdir + "/config.json --dataset " + dataset + " --kind " +
                            ToString(job.split.kind) + " --k " + std::to_string(job.split.k) + " --seed " +
                            std::to_string(job.split.seed) + " --val-fraction " + Exact(job.split.val_fraction) +
                            title + " --out " + qdir;
  const std::string env =
      "set -euo pipefail\n"
      "# One OpenMP thread per CPU the scheduler gave the task, sleeping (not spinning) while it waits.\n"
      "export OMP_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\" OMP_WAIT_POLICY=PASSIVE\n";
  std::ostringstream folds;
  folds << "#!/bin/bash\n# The folds of the study in " << dir.string()
        << ", one a task of a Slurm job array (written by grasp study --slurm).\n"
        << "# Each task trains and tests one fold into fold_K/ only. Re-run fold K alone: sbatch --array=K "
        << s.folds_script.string() << "\n"
        << Header("grasp-study-folds", "#SBATCH --array=0-" + std::to_string(s.folds - 1) + "\n", opt.cpus_per_task,
                  opt.mem_mb, opt.time, opt.partition, "fold_%a.log")
        << env << "exec " << study << " --fold \"$SLURM_ARRAY_TASK_ID\" --threads \"$OMP_NUM_THREADS\"\n";
  WriteScript(s.folds_script, folds.str());
  std::ostringstream merge;
  merge << "#!/bin/bash\n# The report of the study in " << dir.string()
        << " from its folds' test predictions, once the folds' array has ended;\n"
        << "# names the folds that are missing or failed instead of reporting a partial mean (exit 1).\n"
        << Header("grasp-study-merge", "", 1, 2048, "00:30:00", opt.partition, "merge.log") << env << "exec " << study
        << " --merge\n";
  WriteScript(s.merge_script, merge.str());
  std::ostringstream submit;
  submit << "#!/bin/bash\n# Submits the study in " << dir.string()
         << ": the folds' array, then the merge after it (afterany: it runs whatever became of the folds).\n"
         << "set -euo pipefail\ncd " << qdir << "\n"
         << "folds=$(sbatch --parsable folds.sbatch)\nfolds=${folds%%;*}\n"
         << "merge=$(sbatch --parsable --dependency=afterany:\"$folds\" merge.sbatch)\nmerge=${merge%%;*}\n"
         << "echo \"folds: job $folds (array 0-" << s.folds - 1 << "); merge: job $merge after it\"\n";
  WriteScript(s.submit_script, submit.str());
  return s;
}

namespace {

// Runs `command` through the shell, its standard output and error together; returns its exit status (127: not
// found) and sets `output`.
int Run(const std::string& command, std::string* output) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) throw std::runtime_error("cannot start \"" + command + "\"");
  std::array<char, 4096> buf;
  output->clear();
  for (size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) output->append(buf.data(), n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::string JobId(const std::string& parsable) {
  std::string id = parsable.substr(0, parsable.find_first_of(";\n"));
  while (!id.empty() && (id.back() == ' ' || id.back() == '\r')) id.pop_back();
  return id;
}

}  // namespace

SlurmSubmission SubmitSlurmStudy(const SlurmStudy& s) {
  std::string out;
  const std::string cd = "cd " + Quoted(s.dir.string(), "--slurm") + " && ";
  const auto fail = [&](const std::string& what, int rc) {
    if (rc == 127)
      throw std::runtime_error(
          "sbatch not found: is Slurm's client (slurm-client) installed and on PATH? The "
          "scripts are in " +
          s.dir.string() + " (submit.sh submits them)");
    std::string msg = out;
    while (!msg.empty() && msg.back() == '\n') msg.pop_back();
    throw std::runtime_error("sbatch " + what + " failed (exit " + std::to_string(rc) + "): " + msg);
  };
  SlurmSubmission r;
  if (const int rc = Run(cd + "sbatch --parsable folds.sbatch", &out); rc != 0) fail("folds.sbatch", rc);
  r.folds_job = JobId(out);
  if (const int rc = Run(cd + "sbatch --parsable --dependency=afterany:" + r.folds_job + " merge.sbatch", &out);
      rc != 0)
    fail("merge.sbatch", rc);
  r.merge_job = JobId(out);
  return r;
}

}  // namespace grasp::net
