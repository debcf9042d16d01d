// grasp: the toolkit's one command. Each subcommand parses its options, calls the libraries and writes files.
#include <iostream>

#include <malloc.h>

#include <CLI/CLI.hpp>

#include "apps/app_util.h"
#include <grasp/core/io_util.h>

int main(int argc, char** argv) {
  // libtorch allocates and frees tensors of a few MB at every layer; glibc would map and unmap each one (a page
  // fault per page, every step). Keeping freed memory in the heap halved a training epoch's wall time here.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{"grasp: detect, refine and execute robotic grasps from RGB-D images"};
  app.require_subcommand(1);
  std::vector<grasp::app::Command> cmds;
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
