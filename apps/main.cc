// grasp: the toolkit's one command. Each subcommand parses its options, calls the libraries and writes files.
//
// One source, three executables (apps/CMakeLists.txt), so that a verb loads only the libraries it needs (OpenCV's
// image codecs and video I/O alone cost ~60 MB and libtorch ~1 s at start-up, measured on Debian 12's packages):
//   grasp      (GRASP_TIER_SMALL)  runs the verbs that read no image and need no network (plan) itself and hands
//                                  every other command line, --help included, to grasp-img or grasp-net;
//   grasp-img  (GRASP_HANDOVER)    every verb but the network's, which it hands to grasp-net (in a build without
//                                  the network it has no partner, and those verbs exit 2 saying so);
//   grasp-net                      every verb, linked with libtorch (only in a build with the network).
// Handing over is execv of the partner from this program's own folder with the same arguments, before anything is
// parsed: the same process, so a signal or an exit status reaches the caller as if there were one program.
#include <cerrno>
#include <cstring>
#include <iostream>
#include <string>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "apps/app_util.h"
#include <grasp/core/io_util.h>

namespace {

// The verbs that run the detector network, or may (detect and the demo use the shipped model by default, bench real
// a model when given one): these, their --help included, are grasp-net's.
[[maybe_unused]] bool RunsTheNetwork(int argc, char** argv) {
  if (argc < 2) return false;
  const std::string verb = argv[1];
  for (const char* v : {"demo", "detect", "train", "model", "study", "study-report"})
    if (verb == v) return true;
  if (verb == "bench" && argc >= 3) {
    const std::string bench = argv[2];
    return bench == "detect" || bench == "real";
  }
  return false;
}

// The verbs the small `grasp` runs itself (they read no image).
[[maybe_unused]] bool RunsInTheSmallCommand(int argc, char** argv) {
  return argc >= 2 && std::string(argv[1]) == "plan";
}

// Replaces this process with `partner` from this program's own folder (found through /proc/self/exe, so an
// installed or copied set works from anywhere), with the same arguments; returns only when that fails.
[[maybe_unused]] int HandOver(char** argv, const char* partner) {
  const std::string path = (grasp::ThisExecutable().parent_path() / partner).string();
  execv(path.c_str(), argv);
  std::cerr << "error: " << (argv[1] ? argv[1] : "grasp") << " runs in " << path
            << " (installed beside this program): cannot start it: " << std::strerror(errno) << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
#if defined(GRASP_TIER_SMALL)
  if (!RunsInTheSmallCommand(argc, argv)) {
#ifdef GRASP_WITH_NETWORK
    if (RunsTheNetwork(argc, argv)) return HandOver(argv, "grasp-net");
#endif
    return HandOver(argv, "grasp-img");
  }
#elif defined(GRASP_HANDOVER)
  if (RunsTheNetwork(argc, argv)) return HandOver(argv, "grasp-net");
#endif
  grasp::KeepFreedMemoryInTheHeap();
  CLI::App app{"grasp: detect, refine and execute robotic grasps from RGB-D images"};
  app.require_subcommand(1);
  std::vector<grasp::app::Command> cmds;
#if defined(GRASP_TIER_SMALL)
  grasp::app::AddPlan(app, cmds);
#else
  grasp::app::AddDemo(app, cmds);
  grasp::app::AddSynth(app, cmds);
  grasp::app::AddDataset(app, cmds);
  grasp::app::AddSplit(app, cmds);
  grasp::app::AddGroundTruth(app, cmds);
  grasp::app::AddDetect(app, cmds);
  grasp::app::AddEval(app, cmds);
  grasp::app::AddDraw(app, cmds);
  grasp::app::AddRefine(app, cmds);
  grasp::app::AddTrain(app, cmds);
  grasp::app::AddModel(app, cmds);
  grasp::app::AddStudy(app, cmds);
  grasp::app::AddStudyReport(app, cmds);
  grasp::app::AddPlan(app, cmds);
  grasp::app::AddCalibrate(app, cmds);
  grasp::app::AddSynthRecording(app, cmds);
  grasp::app::AddSimArm(app, cmds);
  grasp::app::AddExecute(app, cmds);
  grasp::app::AddCalibrateSession(app, cmds);
  grasp::app::AddFrames(app, cmds);
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks (JSON on standard output)");
  bench->require_subcommand(1);
  grasp::app::AddBenchRefine(*bench, cmds);
  grasp::app::AddBenchRefineDataset(*bench, cmds);
  grasp::app::AddBenchDetect(*bench, cmds);
  grasp::app::AddBenchReal(*bench, cmds);
  grasp::app::AddBenchCalibrate(*bench, cmds);
#endif
  CLI11_PARSE(app, argc, argv);
  // Exit codes (docs/conventions.md): 0 done, 2 bad input (InputError: the message names the file), 1 anything else,
  // among it an output that cannot be written (OutputError: the message names the output and the system's reason).
  int rc = 0;
  try {
    for (auto& c : cmds)
      if (c.sub->parsed()) {
        rc = c.run();
        break;
      }
  } catch (const grasp::OutputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  } catch (const grasp::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  // What a command prints to standard output is an output too (the benches' JSON): a full disk there is an error.
  std::cout.flush();
  if (!std::cout) {
    std::cerr << "error: standard output: cannot write (a full disk?)\n";
    return rc ? rc : 1;
  }
  return rc;
}
