// Values at every edge of the command line (issue 13): every numeric option of every subcommand given nan, inf,
// -1, 0, 1e10 and abc is refused at parse time with exit status 2 and a message naming the option, unless the table
// below gives the value a documented meaning. The command lines are parsed in-process by the very subcommands
// `grasp` registers (apps/ as a library), each followed by --help: a refused value throws before the help, an
// accepted one reaches it; nothing runs. The numeric options are found by walking the parsed app, so a new one
// missing from the table fails the test. (tests/cli_values_test.sh runs the binary for the exit status itself.)
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "apps/app_util.h"
#include <grasp/pipeline/detect_request.h>

namespace grasp::app {
namespace {

// What apps/main.cc registers, in its order (checked against main.cc below).
const std::vector<std::string> kRegistered = {"AddDemo",
                                              "AddSynth",
                                              "AddDataset",
                                              "AddSplit",
                                              "AddGroundTruth",
                                              "AddDetect",
                                              "AddEval",
                                              "AddDraw",
                                              "AddRefine",
                                              "AddTrain",
                                              "AddModel",
                                              "AddStudy",
                                              "AddStudyReport",
                                              "AddPlan",
                                              "AddCalibrate",
                                              "AddSynthRecording",
                                              "AddSimArm",
                                              "AddExecute",
                                              "AddCalibrateSession",
                                              "AddFrames",
                                              "AddBenchRefine",
                                              "AddBenchRefineDataset",
                                              "AddBenchDetect",
                                              "AddBenchReal",
                                              "AddBenchCalibrate"};

std::unique_ptr<CLI::App> MakeApp(std::vector<Command>* cmds) {
  auto app = std::make_unique<CLI::App>("grasp");
  app->require_subcommand(1);
  AddDemo(*app, *cmds);
  AddSynth(*app, *cmds);
  AddDataset(*app, *cmds);
  AddSplit(*app, *cmds);
  AddGroundTruth(*app, *cmds);
  AddDetect(*app, *cmds);
  AddEval(*app, *cmds);
  AddDraw(*app, *cmds);
  AddRefine(*app, *cmds);
  AddTrain(*app, *cmds);
  AddModel(*app, *cmds);
  AddStudy(*app, *cmds);
  AddStudyReport(*app, *cmds);
  AddPlan(*app, *cmds);
  AddCalibrate(*app, *cmds);
  AddSynthRecording(*app, *cmds);
  AddSimArm(*app, *cmds);
  AddExecute(*app, *cmds);
  AddCalibrateSession(*app, *cmds);
  AddFrames(*app, *cmds);
  CLI::App* bench = app->add_subcommand("bench", "Benchmarks");
  bench->require_subcommand(1);
  AddBenchRefine(*bench, *cmds);
  AddBenchRefineDataset(*bench, *cmds);
  AddBenchDetect(*bench, *cmds);
  AddBenchReal(*bench, *cmds);
  AddBenchCalibrate(*bench, *cmds);
  return app;
}

std::vector<std::string> Words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Parses `grasp ARGS --help`: {0, ""} when the help was reached (every value accepted), else CLI11's exit status
// and message.
std::pair<int, std::string> Parse(const std::vector<std::string>& args) {
  std::vector<Command> cmds;
  const auto app = MakeApp(&cmds);
  std::vector<std::string> reversed = {"--help"};  // CLI11 takes the arguments last first
  reversed.insert(reversed.end(), args.rbegin(), args.rend());
  try {
    app->parse(reversed);
    return {-1, "parsed without reaching --help"};
  } catch (const CLI::CallForHelp&) {
    return {0, ""};
  } catch (const CLI::ParseError& e) {
    return {e.get_exit_code(), e.what()};
  }
}

struct Row {
  const char* sub;  // subcommand words
  const char* option;
  std::set<std::string> meaningful;  // of "-1" and "0": values with a documented meaning
  const char* why;
};

const std::set<std::string> kZero = {"0"}, kSigned = {"-1", "0"};

// Every numeric option; `meaningful` lists the values of the tried ones the option documents.
const std::vector<Row> kTable = {
    {"sim-arm", "--time-scale", {}, ""},
    {"sim-arm", "--seed", kZero, "a seed like any other"},
    {"sim-arm", "--repeatability-mm", kZero, "a perfect arm"},
    {"execute", "--rank", kZero, "the best planned grasp"},
    {"execute", "--speed-pct", {}, ""},
    {"execute", "--tolerance-mm", {}, ""},
    {"execute", "--move-timeout-s", {}, ""},
    {"execute", "--answer-timeout-ms", {}, ""},
    {"calibrate session", "--marker-z-m", kZero, "the marker in the flange's plane"},
    {"calibrate session", "--poses", {}, ""},
    {"calibrate session", "--target-mm", kZero, "off"},
    {"calibrate session", "--seed", kZero, "a seed like any other"},
    {"calibrate session", "--speed-pct", {}, ""},
    {"calibrate session", "--move-timeout-s", {}, ""},
    {"calibrate session", "--answer-timeout-ms", {}, ""},
    {"calibrate", "--marker-z-m", kZero, "the marker in the flange's plane"},
    {"calibrate", "--camera-z-m", kZero, "the camera in the flange's plane"},
    {"calibrate", "--corner-sigma-px", {}, ""},
    {"calibrate plan", "--count", {}, ""},
    {"synth-recording", "--poses", {}, ""},
    {"synth-recording", "--corner-noise-px", kZero, "exact corners"},
    {"synth-recording", "--robot-noise-mm", kZero, "an exact arm"},
    {"synth-recording", "--robot-noise-deg", kZero, "an exact arm"},
    {"synth-recording", "--seed", kZero, "a seed like any other"},
    {"bench calibrate", "--trials", {}, ""},
    {"bench calibrate", "--seed", kZero, "a seed like any other"},
    {"synth", "--count", {}, ""},
    {"synth", "--seed", kZero, "a seed like any other"},
    {"synth", "--first-id", kZero, "pcd0000"},
    {"synth", "--gripper-opening-mm", {}, ""},
    {"synth", "--min-objects", {}, ""},
    {"synth", "--max-objects", {}, ""},
    {"synth", "--tilt-deg", kZero, "straight down"},
    {"synth", "--table-z-mm", kSigned, "a height in the base frame, either sign"},
    {"dataset", "--resize", {}, ""},
    {"split", "--folds", {}, ""},
    {"split", "--seed", kZero, "a seed like any other"},
    {"split", "--val-fraction", kZero, "no validation part"},
    {"gt", "--rotate", kSigned, "an angle, either sign"},
    {"detect", "--threshold", kZero, "every grasp a candidate"},
    {"detect", "--gripper-opening-mm", kZero, "no ranking by the gripper (the default)"},
    {"detect", "--candidates", {}, ""},
    {"detect", "--keep", kZero, "every detection written"},
    {"detect", "--scale", {}, ""},
    {"detect", "--px-per-m", {}, ""},
    {"demo", "--count", {}, ""},
    {"demo", "--seed", kZero, "a seed like any other"},
    {"demo", "--table-z-mm", kSigned, "a height in the base frame, either sign"},
    {"eval", "--folds", {}, ""},
    {"eval", "--seed", kZero, "a seed like any other"},
    {"eval", "--val-fraction", kZero, "no validation part"},
    {"eval", "--fold", kZero, "the first fold"},
    {"eval", "--thresholds", {}, ""},
    {"draw", "--max-candidates", {}, ""},
    {"refine", "--mu", {}, ""},
    {"bench refine-dataset", "--overlays", kZero, "none"},
    {"bench refine", "--scenes", {}, ""},
    {"bench refine", "--seed", kZero, "a seed like any other"},
    {"bench refine", "--restarts", kZero, "one start only (an ablation)"},
    {"bench real", "--top-k", {}, ""},
    {"bench real", "--trials", kZero, "no stability measure"},
    {"bench real", "--threshold", kZero, "every detection kept"},
    {"bench real", "--candidates", {}, ""},
    {"bench real", "--restarts", kZero, "one start only (an ablation)"},
    {"bench real", "--overlay-width", kZero, "the frame's own size"},
    {"plan", "--max-approach-tilt-deg", kZero, "only a vertical approach"},
    {"plan", "--max-closing-tilt-deg", kZero, "only a horizontal closing axis"},
    {"plan", "--pre-grasp-mm", kZero, "no pre-grasp height"},
    {"plan", "--lift-mm", kZero, "no lift"},
    {"plan", "--table-clearance-mm", kZero, "the fingers may touch the table"},
    {"plan", "--table-z-mm", kSigned, "a height in the base frame, either sign"},
    {"plan", "--tool-offset-x-mm", kSigned, "an offset, either sign"},
    {"plan", "--tool-offset-y-mm", kSigned, "an offset, either sign"},
    {"plan", "--tool-offset-z-mm", kSigned, "an offset, either sign"},
    {"plan", "--gripper-closing-angle-deg", kSigned, "an angle, either sign"},
    {"train", "--fold", kZero, "the first fold"},
    {"model", "--set-scale", {}, ""},
    {"train", "--val-fraction", kZero, "no hold-out"},
    {"train", "--val-seed", kZero, "a seed like any other"},
    {"train", "--world-size", {}, ""},
    {"train", "--rank", kZero, "rank 0, the lead"},
    {"study", "--k", {}, ""},
    {"study", "--seed", kZero, "a seed like any other"},
    {"study", "--val-fraction", kZero, "no validation part"},
    {"study", "--fold", kZero, "the first fold"},
    {"study", "--threads", {}, ""},
    {"study", "--cpus-per-task", {}, ""},
    {"study", "--mem-mb", {}, ""},
    {"bench detect", "--runs", {}, ""},
    {"bench detect", "--size", {}, ""},
    {"bench detect", "--threads", {}, ""},
    {"bench detect", "--rem-channels", {}, ""},
    {"bench detect", "--sweep-widths", {}, ""},
    {"bench detect", "--sweep-sizes", {}, ""},
};

// Every numeric option of every subcommand, as "sub words|--option".
void NumericOptions(const CLI::App* app, const std::string& path, std::set<std::string>* out) {
  for (const CLI::Option* o : app->get_options()) {
    const std::string type = o->get_type_name();
    if (type.rfind("FLOAT", 0) == 0 || type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0)
      out->insert(path + "|" + o->get_name());
  }
  for (const CLI::App* sub : app->get_subcommands([](const CLI::App*) { return true; }))
    NumericOptions(sub, (path.empty() ? "" : path + " ") + sub->get_name(), out);
}

TEST(CliOptions, MainRegistersWhatTheTestRegisters) {
  std::ifstream in(std::string(GRASP_SOURCE_DIR) + "/apps/main.cc");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  ASSERT_FALSE(s.empty());
  // The small `grasp` (GRASP_TIER_SMALL) registers only the verbs it runs itself; the full list follows its #else.
  const size_t small = s.find("#if defined(GRASP_TIER_SMALL)\n  grasp::app::");
  ASSERT_NE(small, std::string::npos) << "apps/main.cc: the small command's registrations not found";
  s.erase(small, s.find("#else", small) - small);
  std::vector<std::string> found;
  const std::regex call(R"(grasp::app::(Add\w+)\()");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), call); it != std::sregex_iterator(); ++it)
    found.push_back((*it)[1]);
  EXPECT_EQ(found, kRegistered) << "apps/main.cc registers other subcommands: update MakeApp here";
}

TEST(CliOptions, EveryNumericOptionIsInTheTable) {
  std::vector<Command> cmds;
  const auto app = MakeApp(&cmds);
  std::set<std::string> options;
  NumericOptions(app.get(), "", &options);
  std::set<std::string> table;
  for (const Row& r : kTable) table.insert(std::string(r.sub) + "|" + r.option);
  EXPECT_GE(options.size(), NetworkDetectors().built ? 88u : 72u);
  for (const std::string& o : options) EXPECT_TRUE(table.count(o)) << o << ": a numeric option missing from the table";
  for (const std::string& t : table)
    if (!options.count(t)) {
      EXPECT_FALSE(NetworkDetectors().built) << t << ": in the table but not an option";
    }
}

TEST(CliOptions, EdgeValuesExit2NamingTheOptionUnlessDocumented) {
  int options = 0, tried = 0, accepted = 0;
  for (const Row& r : kTable) {
    std::vector<Command> cmds;
    const auto app = MakeApp(&cmds);
    const CLI::App* sub = app.get();
    for (const std::string& w : Words(r.sub)) sub = sub->get_subcommand(w);
    if (!sub->get_option_no_throw(r.option)) {
      EXPECT_FALSE(NetworkDetectors().built) << r.sub << " " << r.option;
      continue;  // the network's commands in a build without it
    }
    ++options;
    for (const std::string v : {"nan", "inf", "-1", "0", "1e10", "abc"}) {
      ++tried;
      std::vector<std::string> args = Words(r.sub);
      args.push_back(r.option);
      args.push_back(v);
      const auto [code, message] = Parse(args);
      const std::string what = std::string("grasp ") + r.sub + " " + r.option + " " + v;
      if (r.meaningful.count(v)) {
        EXPECT_EQ(code, 0) << what << ": documented (" << r.why << "), yet refused: " << message;
        ++accepted;
      } else {
        EXPECT_EQ(code, 2) << what << ": " << message;
        EXPECT_EQ(message.rfind(std::string(r.option) + ": ", 0), 0u) << what << ": " << message;
      }
    }
  }
  std::cout << "numeric options: " << options << " options, " << tried << " values tried, " << accepted
            << " accepted as documented\n";
}

// The usual values still parse (the defaults' neighbours), and integers reject fractions and exponents.
TEST(CliOptions, OrdinaryValuesParseAndIntegersAreWhole) {
  EXPECT_EQ(Parse({"plan", "--lift-mm", "40", "--table-z-mm", "-52.5"}).first, 0);
  EXPECT_EQ(Parse({"eval", "--thresholds", "0.25,0.3,0.35"}).first, 0);
  EXPECT_EQ(Parse({"synth", "--seed", "18446744073709551615"}).first, 0);
  EXPECT_EQ(Parse({"synth", "--seed", "18446744073709551616"}).first, 2);
  EXPECT_EQ(Parse({"synth", "--count", "2.5"}).first, 2);
  EXPECT_EQ(Parse({"synth", "--count", "1e1"}).first, 2);
  const auto [code, message] = Parse({"eval", "--thresholds", "0.25,nan"});
  EXPECT_EQ(code, 2);
  EXPECT_EQ(message, "--thresholds: must be a finite number, got nan");
}

}  // namespace
}  // namespace grasp::app
