// grasp bench detect: the detector's latency at batch 1 on this machine's cores (detect/net/bench.h measures).
// Compiled only with GRASP_WITH_TORCH (cmd_net_off.cc stands in otherwise).
#include <iostream>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/detect/net/bench.h>
#include <grasp/detect/net/bench_io.h>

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
  IntOption(sub->add_option("--runs", o->runs, "Timed forward passes"), NumberRange::Closed(30, 10000));
  IntOption(sub->add_option("--size", o->size, "Input size in pixels (square)"), NumberRange::Closed(64, 1024));
  IntOption(sub->add_option("--threads", o->threads, "Intra-op threads (OMP_NUM_THREADS=2 on the target machine)"),
            NumberRange::Closed(1, 1024));
  IntOption(sub->add_option("--rem-channels", o->rem_channels, "REM width of the full networks"),
            NumberRange::Closed(8, 65536));
  sub->add_flag("--json", o->json, "Print JSON (the default prints it too)");
  sub->add_option("--out", o->out, "Also write the JSON here");
  sub->add_option("--model", o->model, "The shipped model measured under \"shipped\"");
  RealOption(sub->add_option("--sweep-widths", o->sweep_widths,
                             "Also time the shipped model's network (untrained weights) at these width multipliers..."),
             NumberRange::Closed(0.05, 2))
      ->delimiter(',');
  IntOption(
      sub->add_option("--sweep-sizes", o->sweep_sizes, "...and these input sizes (multiples of 32; default --size)"),
      NumberRange::Closed(64, 1024))
      ->delimiter(',');
  cmds.push_back({sub, [o]() {
                    for (int s : o->sweep_sizes)
                      if (s % 32 != 0)
                        throw InputError("--sweep-sizes: " + std::to_string(s) + " is not a multiple of 32");
                    net::BenchDetectOptions bo;
                    bo.runs = o->runs, bo.warmup = o->warmup, bo.size = o->size, bo.threads = o->threads;
                    bo.rem_channels = o->rem_channels, bo.model = o->model;
                    bo.sweep_widths = o->sweep_widths, bo.sweep_sizes = o->sweep_sizes;
                    const std::string text = net::BenchDetect(bo).dump(1);
                    std::cout << text << "\n";
                    if (!o->out.empty()) WriteFileAtomic(o->out, text + "\n");
                    return 0;
                  }});
}

}  // namespace grasp::app
