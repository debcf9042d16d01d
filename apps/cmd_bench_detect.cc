// grasp bench detect: the detector's latency at batch 1 on this machine's cores.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>

#include <nlohmann/json.hpp>

#include "apps/app_util.h"
#include <grasp/detect/net/detector.h>
#include <grasp/detect/net/grasp_net.h>

namespace grasp::app {

void AddBenchDetect(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts {
    int runs = 30, warmup = 5, size = 320, threads = 2, rem_channels = 256;
    std::string out, model = (ShippedDataDir() / "models" / "rem" / "model.pt").string();
    bool json = false;
    std::vector<double> sweep_widths;
    std::vector<int> sweep_sizes;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = bench.add_subcommand(
      "detect", "Latency at batch 1 (median of --runs after warm-up), FLOPs and GFLOP/s of the detector networks");
  sub->add_option("--runs", o->runs, "Timed forward passes")->check(CLI::Range(30, 10000));
  sub->add_option("--size", o->size, "Input size in pixels (square)")->check(CLI::Range(64, 1024));
  sub->add_option("--threads", o->threads, "Intra-op threads (OMP_NUM_THREADS=2 on the target machine)");
  sub->add_option("--rem-channels", o->rem_channels, "REM width of the full networks");
  sub->add_flag("--json", o->json, "Print JSON (the default prints it too)");
  sub->add_option("--out", o->out, "Also write the JSON here");
  sub->add_option("--model", o->model, "The shipped model measured under \"shipped\"");
  sub->add_option("--sweep-widths", o->sweep_widths,
                  "Also time the shipped model's network (untrained weights) at these width multipliers...")
      ->delimiter(',')
      ->check(CLI::Range(0.05, 2.0));
  sub->add_option("--sweep-sizes", o->sweep_sizes, "...and these input sizes (multiples of 32; default --size)")
      ->delimiter(',')
      ->check(CLI::Range(64, 1024));
  cmds.push_back({sub, [o]() {
                    torch::set_num_threads(o->threads);
                    torch::NoGradGuard ng;
                    for (int s : o->sweep_sizes)
                      if (s % 32 != 0)
                        throw InputError("--sweep-sizes: " + std::to_string(s) + " is not a multiple of 32");
                    const auto measure = [&](const net::GraspNetConfig& cfg, net::GraspNet model, int size) {
                      model->eval();
                      const torch::Tensor x = torch::rand({1, 3, size, size});
                      for (int i = 0; i < o->warmup; ++i) model->forward(x);
                      std::vector<double> ms;
                      for (int i = 0; i < o->runs; ++i) {
                        const auto t0 = std::chrono::steady_clock::now();
                        model->forward(x);
                        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
                      }
                      std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
                      const double med = ms[ms.size() / 2];
                      const double gflop = net::GraspNetGflop(cfg, size);
                      int64_t params = 0;
                      for (const auto& p : model->parameters()) params += p.numel();
                      return nlohmann::json{{"latency_ms_median", med},
                                            {"gflop", gflop},
                                            {"gflops_per_s", gflop / (med / 1000)},
                                            {"parameters", params},
                                            {"width", cfg.width},
                                            {"rem", cfg.rem},
                                            {"rem_channels", cfg.rem ? cfg.rem_channels : 0}};
                    };
                    // Two networks timed in interleaved pairs (A B, then B A, alternating, so that a load that
                    // comes and goes hits both alike): the median of the per-pair ratios A / B and its spread.
                    const auto paired = [&](net::GraspNet a, net::GraspNet b, int size) {
                      a->eval(), b->eval();
                      const torch::Tensor x = torch::rand({1, 3, size, size});
                      for (int i = 0; i < o->warmup; ++i) a->forward(x), b->forward(x);
                      const auto time = [&](net::GraspNet& m) {
                        const auto t0 = std::chrono::steady_clock::now();
                        m->forward(x);
                        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                            .count();
                      };
                      std::vector<double> ratio;
                      for (int i = 0; i < o->runs; ++i) {
                        double ta, tb;
                        if (i % 2 == 0) ta = time(a), tb = time(b);
                        else tb = time(b), ta = time(a);
                        ratio.push_back(ta / tb);
                      }
                      std::sort(ratio.begin(), ratio.end());
                      const auto q = [&](double f) { return ratio[static_cast<size_t>(f * (ratio.size() - 1) + 0.5)]; };
                      const double med = q(0.5);
                      std::vector<double> dev;
                      for (double r : ratio) dev.push_back(std::fabs(r - med));
                      std::sort(dev.begin(), dev.end());
                      return nlohmann::json{{"median", med},
                                            {"p10", q(0.1)},
                                            {"p90", q(0.9)},
                                            {"mad", dev[dev.size() / 2]},
                                            {"pairs", ratio.size()}};
                    };
                    net::GraspNetConfig full_rem;
                    full_rem.rem_channels = o->rem_channels;
                    net::GraspNetConfig full_plain = full_rem;
                    full_plain.rem = false;
                    nlohmann::json j = {{"input", {{"size", o->size}, {"batch", 1}}},
                                        {"threads", o->threads},
                                        {"runs", o->runs},
                                        {"full_rem", measure(full_rem, net::GraspNet(full_rem), o->size)},
                                        {"full_plain", measure(full_plain, net::GraspNet(full_plain), o->size)}};
                    j["rem_over_plain_paired"] =
                        paired(net::GraspNet(full_rem), net::GraspNet(full_plain), o->size);
                    net::GraspNetConfig family;  // what the sweep varies: the shipped network's width and input
                    if (std::filesystem::exists(o->model)) {
                      net::ModelMeta meta;
                      net::GraspNet shipped = net::LoadModel(o->model, &meta);
                      family = meta.net;
                      j["shipped"] = measure(meta.net, shipped, o->size);
                      j["shipped"]["model"] = o->model;
                      if (meta.net.rem) {  // the shipped network against itself without the REM, paired
                        net::GraspNetConfig plain = meta.net;
                        plain.rem = false;
                        j["shipped_rem_over_plain_paired"] = paired(shipped, net::GraspNet(plain), o->size);
                      }
                    } else {  // the key is present and says why there is no number
                      j["shipped"] = {{"latency_ms_median", nullptr}, {"gflop", nullptr}, {"gflops_per_s", nullptr},
                                      {"note", "no model file at " + o->model}};
                    }
                    if (!o->sweep_widths.empty()) {
                      const std::vector<int> sizes = o->sweep_sizes.empty() ? std::vector<int>{o->size}
                                                                            : o->sweep_sizes;
                      j["sweep"] = nlohmann::json::array();
                      for (double w : o->sweep_widths)
                        for (int size : sizes) {
                          net::GraspNetConfig c = family;
                          c.width = w;
                          nlohmann::json r = measure(c, net::GraspNet(c), size);
                          r["size"] = size;
                          j["sweep"].push_back(r);
                        }
                    }
                    // The ratio of two medians timed one after the other: moves with the machine's load; the
                    // paired median above is the one to trust on a shared machine.
                    j["rem_over_plain"] = j["full_rem"]["latency_ms_median"].get<double>() /
                                          j["full_plain"]["latency_ms_median"].get<double>();
                    const std::string text = j.dump(1);
                    std::cout << text << "\n";
                    if (!o->out.empty()) WriteFileAtomic(o->out, text + "\n");
                    return 0;
                  }});
}

}  // namespace grasp::app
