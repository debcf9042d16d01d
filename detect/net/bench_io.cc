#include <grasp/detect/net/bench_io.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <grasp/detect/net/grasp_net.h>
#include <grasp/detect/net/model_file.h>

namespace grasp::net {

namespace {

double ElapsedMs(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The median latency of `runs` forward passes after `warmup`, with the network's size.
nlohmann::json Measure(const BenchDetectOptions& o, const GraspNetConfig& cfg, GraspNet model, int size) {
  model->eval();
  const torch::Tensor x = torch::rand({1, 3, size, size});
  for (int i = 0; i < o.warmup; ++i) model->forward(x);
  std::vector<double> ms;
  for (int i = 0; i < o.runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    model->forward(x);
    ms.push_back(ElapsedMs(t0));
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  const double med = ms[ms.size() / 2];
  const double gflop = GraspNetGflop(cfg, size);
  int64_t params = 0;
  for (const auto& p : model->parameters()) params += p.numel();
  return nlohmann::json{{"latency_ms_median", med},
                        {"gflop", gflop},
                        {"gflops_per_s", gflop / (med / 1000)},
                        {"parameters", params},
                        {"width", cfg.width},
                        {"rem", cfg.rem},
                        {"rem_channels", cfg.rem ? cfg.rem_channels : 0}};
}

// Two networks timed in interleaved pairs (A B, then B A, alternating, so that a load that comes and goes hits
// both alike): the median of the per-pair ratios A / B and its spread.
nlohmann::json Paired(const BenchDetectOptions& o, GraspNet a, GraspNet b, int size) {
  a->eval(), b->eval();
  const torch::Tensor x = torch::rand({1, 3, size, size});
  for (int i = 0; i < o.warmup; ++i) a->forward(x), b->forward(x);
  const auto time = [&](GraspNet& m) {
    const auto t0 = std::chrono::steady_clock::now();
    m->forward(x);
    return ElapsedMs(t0);
  };
  std::vector<double> ratio;
  for (int i = 0; i < o.runs; ++i) {
    double ta, tb;
    if (i % 2 == 0)
      ta = time(a), tb = time(b);
    else
      tb = time(b), ta = time(a);
    ratio.push_back(ta / tb);
  }
  std::sort(ratio.begin(), ratio.end());
  const auto q = [&](double f) { return ratio[static_cast<size_t>(f * (ratio.size() - 1) + 0.5)]; };
  const double med = q(0.5);
  std::vector<double> dev;
  for (double r : ratio) dev.push_back(std::fabs(r - med));
  std::sort(dev.begin(), dev.end());
  return nlohmann::json{
      {"median", med}, {"p10", q(0.1)}, {"p90", q(0.9)}, {"mad", dev[dev.size() / 2]}, {"pairs", ratio.size()}};
}

}  // namespace

nlohmann::json BenchDetect(const BenchDetectOptions& o) {
  o.Check();
  torch::set_num_threads(o.threads);
  torch::NoGradGuard ng;
  GraspNetConfig full_rem;
  full_rem.rem_channels = o.rem_channels;
  GraspNetConfig full_plain = full_rem;
  full_plain.rem = false;
  nlohmann::json j = {{"input", {{"size", o.size}, {"batch", 1}}},
                      {"threads", o.threads},
                      {"runs", o.runs},
                      {"full_rem", Measure(o, full_rem, GraspNet(full_rem), o.size)},
                      {"full_plain", Measure(o, full_plain, GraspNet(full_plain), o.size)}};
  j["rem_over_plain_paired"] = Paired(o, GraspNet(full_rem), GraspNet(full_plain), o.size);
  GraspNetConfig family;  // what the sweep varies: the shipped network's width and input
  if (!o.model.empty() && std::filesystem::exists(o.model)) {
    ModelMeta meta;
    GraspNet shipped = LoadModel(o.model, &meta);
    family = meta.net;
    j["shipped"] = Measure(o, meta.net, shipped, o.size);
    j["shipped"]["model"] = o.model.string();
    if (meta.net.rem) {  // the shipped network against itself without the REM, paired
      GraspNetConfig plain = meta.net;
      plain.rem = false;
      j["shipped_rem_over_plain_paired"] = Paired(o, shipped, GraspNet(plain), o.size);
    }
  } else {  // the key is present and says why there is no number
    j["shipped"] = {{"latency_ms_median", nullptr},
                    {"gflop", nullptr},
                    {"gflops_per_s", nullptr},
                    {"note", "no model file at " + o.model.string()}};
  }
  if (!o.sweep_widths.empty()) {
    const std::vector<int> sizes = o.sweep_sizes.empty() ? std::vector<int>{o.size} : o.sweep_sizes;
    j["sweep"] = nlohmann::json::array();
    for (double w : o.sweep_widths)
      for (int size : sizes) {
        GraspNetConfig c = family;
        c.width = w;
        nlohmann::json r = Measure(o, c, GraspNet(c), size);
        r["size"] = size;
        j["sweep"].push_back(r);
      }
  }
  // The ratio of two medians timed one after the other: moves with the machine's load; the paired median above is
  // the one to trust on a shared machine.
  j["rem_over_plain"] =
      j["full_rem"]["latency_ms_median"].get<double>() / j["full_plain"]["latency_ms_median"].get<double>();
  return j;
}

}  // namespace grasp::net
