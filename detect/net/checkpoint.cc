#include <grasp/detect/net/checkpoint.h>

#include <optional>
#include <sstream>
#include <vector>

#include <grasp/core/io_util.h>
#include <grasp/core/zip_reader.h>
#include <grasp/detect/net/model_file.h>

namespace grasp::net {

namespace {

const char* kWhat = "checkpoint";

std::string StateKey(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }

void FillCheckpoint(torch::serialize::OutputArchive& ar, GraspNet& model, GraspNet* ema, torch::optim::Adam& opt,
                    const std::string& state) {
  torch::serialize::OutputArchive m, a, e;
  model->save(m);
  ar.write("model", m);
  if (ema) {
    (*ema)->save(e);
    ar.write("ema", e);
  }
  const std::vector<torch::Tensor> params = model->parameters();
  std::vector<int64_t> steps;
  for (size_t i = 0; i < params.size(); ++i) {
    const auto it = opt.state().find(StateKey(params[i]));
    torch::Tensor m1, m2;
    if (it != opt.state().end()) {
      const auto& s = static_cast<const torch::optim::AdamParamState&>(*it->second);
      // Copies: libtorch's pickler memoizes a tensor another owner holds too (use count above 1), and the reference
      // checkpoint's zeros have no other owner; so that both pickles have one structure, neither has.
      m1 = s.exp_avg().clone(), m2 = s.exp_avg_sq().clone();
      steps.push_back(s.step());
    } else {
      m1 = torch::zeros_like(params[i]), m2 = torch::zeros_like(params[i]);
      steps.push_back(0);
    }
    a.write("exp_avg_" + std::to_string(i), m1);
    a.write("exp_avg_sq_" + std::to_string(i), m2);
  }
  a.write("steps", torch::tensor(steps, torch::kLong));
  ar.write("adam", a);
  ar.write("state", c10::IValue(state));
}

// The checkpoint this build writes for `cfg` (a fresh network, Adam without state, a placeholder state string):
// what CheckArchive compares a checkpoint with. Made once per resume.
const char* kStatePlaceholder = "\x01grasp train: the training state\x01";
ArchiveReference CheckpointReference(const TrainConfig& cfg) {
  GraspNet model(cfg.net);
  std::optional<GraspNet> ema;
  if (cfg.train.ema > 0) ema.emplace(cfg.net);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(cfg.train.lr));
  torch::serialize::OutputArchive ar;
  FillCheckpoint(ar, model, ema ? &*ema : nullptr, opt, kStatePlaceholder);
  return MakeArchiveReference(ar, kStatePlaceholder);
}

}  // namespace

void SaveCheckpoint(const std::filesystem::path& path, GraspNet& model, GraspNet* ema, torch::optim::Adam& opt,
                    const std::string& state) {
  torch::serialize::OutputArchive ar;
  FillCheckpoint(ar, model, ema, opt, state);
  SaveArchiveAtomic(ar, path);
}

std::string LoadCheckpoint(const std::filesystem::path& path, const TrainConfig& cfg, GraspNet& model, GraspNet* ema,
                           torch::optim::Adam& opt) {
  const std::string where = path.string();
  if (!std::filesystem::is_regular_file(path)) throw InputError(where + ": checkpoint not found");
  const std::string bytes = ReadTextFile(path);
  const std::vector<ZipEntry> entries = ZipEntries(bytes, where, kWhat);
  // grasp train before 2026-12-21 wrote Adam's own serialisation, which names its version.
  if (const ZipEntry* pkl = FindZipEntry(entries, "data.pkl");
      pkl && pkl->method == 0 && bytes.find("pytorch_version", pkl->data) < pkl->data + pkl->size)
    throw InputError(where +
                     ": a checkpoint of grasp train before 2026-12-21 (Adam's state keyed by memory "
                     "addresses, which cannot be checked): start the run again in a new folder");
  CheckArchive(bytes, entries, CheckpointReference(cfg), where, kWhat, "run's config.json");
  torch::serialize::InputArchive ar, m, a;
  c10::IValue v;
  std::vector<torch::Tensor> m1, m2;
  torch::Tensor steps;
  const std::vector<torch::Tensor> params = model->parameters();
  try {
    std::istringstream in(bytes);
    ar.load_from(in);
    ar.read("model", m);
    model->load(m);
    if (ema) {
      torch::serialize::InputArchive e;
      ar.read("ema", e);
      (*ema)->load(e);
    }
    ar.read("adam", a);
    for (size_t i = 0; i < params.size(); ++i) {
      torch::Tensor t1, t2;
      a.read("exp_avg_" + std::to_string(i), t1);
      a.read("exp_avg_sq_" + std::to_string(i), t2);
      m1.push_back(t1), m2.push_back(t2);
    }
    a.read("steps", steps);
    ar.read("state", v);
  } catch (const std::exception& e) {
    const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
    const std::string msg = c10_error ? c10_error->what_without_backtrace() : e.what();
    throw InputError(where + ": unreadable checkpoint (" + msg.substr(0, msg.find('\n')).substr(0, 200) + ")");
  }
  if (!v.isString()) throw InputError(where + ": state: damaged checkpoint (not a string)");
  if (steps.scalar_type() != torch::kLong || steps.dim() != 1 || steps.numel() != static_cast<int64_t>(params.size()))
    throw InputError(where + ": adam: damaged checkpoint (its step counts do not fit the network)");
  opt.state().clear();
  for (size_t i = 0; i < params.size(); ++i) {
    const int64_t step = steps[static_cast<int64_t>(i)].item<int64_t>();
    if (step < 0) throw InputError(where + ": adam: damaged checkpoint (a negative step count)");
    if (step == 0) continue;
    if (!m1[i].sizes().equals(params[i].sizes()) || !m2[i].sizes().equals(params[i].sizes()))
      throw InputError(where + ": adam: damaged checkpoint (a moment estimate does not fit its parameter)");
    auto st = std::make_unique<torch::optim::AdamParamState>();
    st->step(step);
    st->exp_avg(m1[i]);
    st->exp_avg_sq(m2[i]);
    opt.state()[StateKey(params[i])] = std::move(st);
  }
  return v.toStringRef();
}

}  // namespace grasp::net
