// Choosing the grasp to execute from a targets file, and a whole execution on a simulated arm served for the run
// (ExecuteOnSimulatedArm, what grasp demo --execute-sim does), and an ArmLink opened on a simulated arm.
#include <grasp/arm/execute.h>

#include <atomic>
#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <grasp/arm/sim_arm.h>
#include <grasp/kinematics/dobot_kinematics.h>
#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp::arm {
namespace {

PlannedGrasp Grasp(const std::string& image, int index, double y_mm) {
  PlannedGrasp g;
  g.image_id = image;
  g.index = index;
  g.fingers_above_table_mm = 3;
  const kinematics::DobotGeometry geo;
  for (const auto& [name, grip, z] : {std::tuple<const char*, const char*, double>{"pre_grasp", "open", 10},
                                      {"grasp", "close", -40},
                                      {"lift", "closed", 10}}) {
    Waypoint w;
    w.name = name, w.gripper = grip;
    w.pose = {240, y_mm, z, 15};
    w.joints = kinematics::InverseKinematics(w.pose, geo);
    g.waypoints.push_back(w);
  }
  return g;
}

// A grasp of a targets file: planned (Grasp's waypoints), or rejected for a reason.
pipeline::TargetGrasp Planned(int index, double y_mm) {
  const PlannedGrasp g = Grasp("b", index, y_mm);
  pipeline::TargetGrasp t;
  t.index = index;
  t.plan.emplace();
  t.plan->executable = true;
  t.plan->waypoints = g.waypoints;
  t.plan->fingers_above_table_mm = g.fingers_above_table_mm;
  return t;
}
pipeline::TargetGrasp Rejected(int index) {
  pipeline::TargetGrasp t;
  t.index = index;
  t.reasons = {{"not_refined", "no grasp3d: run grasp refine first"}};
  return t;
}

// Image a: nothing planned; image b: two planned grasps with a rejected one between them.
Targets TwoImages() {
  Targets t;
  t.path = "t.json";
  t.images.push_back({"a", std::nullopt, {Rejected(0)}});
  t.images.push_back({"b", 0, {Planned(2, -60), Rejected(3), Planned(5, -40)}});
  return t;
}

TEST(SelectGrasp, FirstImageWithAPlanOrTheNamedOneAndRank) {
  const Targets t = TwoImages();
  EXPECT_EQ(SelectGrasp(t, std::nullopt).index, 2);
  EXPECT_EQ(SelectGrasp(t, std::nullopt, 1).index, 5);
  EXPECT_EQ(SelectGrasp(t, std::string("b"), 1).index, 5);
  EXPECT_EQ(SelectGrasp(t, std::string("b"), 1).image_id, "b");
  EXPECT_EQ(SelectGrasp(t, std::string("b"), 1).waypoints[0].pose.y_mm, -40);
  EXPECT_EQ(SelectGrasp(t, std::string("b"), 1).fingers_above_table_mm, 3);
  EXPECT_THROW(SelectGrasp(t, std::string("a")), InputError);  // no planned grasp
  EXPECT_THROW(SelectGrasp(t, std::string("c")), InputError);  // no such image
  EXPECT_THROW(SelectGrasp(t, std::nullopt, 2), InputError);   // no such rank
  EXPECT_THROW(SelectGrasp(t, std::nullopt, -1), InputError);
  Targets none;
  none.images.push_back({"a", std::nullopt, {Rejected(0)}});
  EXPECT_THROW(SelectGrasp(none, std::nullopt), InputError);
}

// What grasp execute prints before sending anything: the grasp's waypoints, or its problems.
TEST(ExecuteRequest, WaypointsAndProblemsAsPrintedAndTheDefaultLog) {
  const std::string text = FormatWaypoints(Grasp("b", 2, -60));
  EXPECT_EQ(text.rfind("grasp 2 of image b:\n  pre_grasp  (240.00, -60.00, 10.00) mm  r 15.00 deg  J ", 0), 0u) << text;
  EXPECT_NE(text.find("  gripper open\n  grasp      (240.00, -60.00, -40.00) mm"), std::string::npos) << text;
  EXPECT_EQ(FormatProblems({"grasp: lower than the grasp itself", "x"}),
            "error: grasp: lower than the grasp itself\nerror: x\nnothing sent: the grasp fails 2 check(s)\n");
  ExecuteRequest r;
  r.targets = "t.json";
  EXPECT_EQ(r.LogPath(), "t.json.execute.jsonl");
  r.log = "l.jsonl";
  EXPECT_EQ(r.LogPath(), "l.jsonl");
  r.port.clear();
  try {
    ExecuteOnPort(Grasp("b", 2, -60), r);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--port is required unless --dry-run");
  }
}

// grasp sim-arm's faults and joint offsets from their text, errors naming the option.
TEST(SimArmRequest, FaultsAndOffsetsFromTheirTextNamingTheOption) {
  SimArmRequest r;
  r.faults = {"no-answer:3"};
  r.joint_offsets = {"j2=1.5"};
  const SimArmOptions so = r.Options();
  ASSERT_EQ(so.faults.size(), 1u);
  EXPECT_EQ(so.faults[0].move, 3);
  EXPECT_EQ(so.joint_offset_deg[1], 1.5);
  r.faults = {"bogus"};
  EXPECT_THROW(
      {
        try {
          r.Options();
        } catch (const InputError& e) {
          EXPECT_EQ(std::string(e.what()).rfind("--fault: ", 0), 0u) << e.what();
          throw;
        }
      },
      InputError);
  r.faults.clear();
  r.joint_offsets = {"j9=1"};
  EXPECT_THROW(r.Options(), InputError);
}

TEST(ExecuteOnSimulatedArm, ReachesEveryWaypointAndStopsItsServer) {
  test::TempDir dir;
  SimArmOptions so;
  so.time_scale = 20;
  ExecuteOptions eo;
  eo.move_timeout_s = 5;
  const ExecuteResult r =
      ExecuteOnSimulatedArm(Grasp("b", 2, -60), (dir / "arm.pty").string(), (dir / "log.jsonl").string(), so, eo);
  ASSERT_TRUE(r.ok) << r.failed_step << ": " << r.cause;
  ASSERT_EQ(r.reached.size(), 3u);
  for (const WaypointResult& w : r.reached) EXPECT_LT(w.error_mm, 0.5) << w.name;
  EXPECT_TRUE(std::filesystem::exists(dir / "log.jsonl"));
}

TEST(ArmLink, OpensTheLogAndTheClientOnTheDevice) {
  test::TempDir dir;
  const std::string link = (dir / "arm.pty").string();
  std::atomic<bool> stop{false}, ready{false};
  SimArmOptions so;
  so.time_scale = 20;
  std::thread server([&]() { ServeSimArm(link, so, stop, [&](const std::string&) { ready = true; }); });
  while (!ready) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  {
    ArmLink arm(link, (dir / "log.jsonl").string());
    EXPECT_TRUE(ActiveAlarms(arm.client.GetAlarms()).empty());
  }
  stop = true;
  server.join();
  EXPECT_GT(std::filesystem::file_size(dir / "log.jsonl"), 0u);
  EXPECT_THROW(ArmLink((dir / "no-such-device").string(), (dir / "log2.jsonl").string()), std::exception);
}

TEST(ParseJointOffset, JointEqualsDegrees) {
  const JointOffset j = ParseJointOffset("j2=1.5");
  EXPECT_EQ(j.joint, 1);
  EXPECT_EQ(j.deg, 1.5);
  EXPECT_EQ(ParseJointOffset("J4=-2").joint, 3);
  for (const char* bad : {"j5=1", "j2:1", "j2=", "j2=x", "x2=1", "j2=nan"})
    EXPECT_THROW(ParseJointOffset(bad), std::invalid_argument) << bad;
}

std::vector<std::string> Lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// The packet log is appended to: a run killed within its last line leaves a fragment without a newline; the next
// run's log ends it first, so that its own lines stay whole.
TEST(CommandLog, AFragmentLeftByAKilledRunIsEndedBeforeTheNextRunsLines) {
  test::TempDir dir;
  const auto p = dir.path() / "log.jsonl";
  {
    std::ofstream f(p);
    f << "{\"t\": 0, \"dir\": \"note\", \"text\": \"whole\"}\n{\"t\": 1, \"di";
  }
  {
    CommandLog log(p.string());
    log.Line("note", "next run");
    EXPECT_FALSE(log.failed());
  }
  const auto lines = Lines(p);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1], "{\"t\": 1, \"di");
  EXPECT_EQ(nlohmann::json::parse(lines[2]).at("text"), "next run");
}

TEST(CommandLog, TwoLogsAppendingToOneFileInterleaveWholeLines) {
  test::TempDir dir;
  const auto p = dir.path() / "log.jsonl";
  std::vector<std::thread> threads;
  for (int k = 0; k < 2; ++k)
    threads.emplace_back([&p, k]() {
      CommandLog log(p.string());
      for (int i = 0; i < 300; ++i) log.Line("note", std::string(300, k ? 'b' : 'a'));
    });
  for (auto& t : threads) t.join();
  const auto lines = Lines(p);
  ASSERT_EQ(lines.size(), 600u);
  for (const std::string& l : lines) EXPECT_EQ(nlohmann::json::parse(l).at("text").get<std::string>().size(), 300u);
}

TEST(CommandLog, ALogThatCannotBeOpenedOrWrittenIsAnOutputErrorNamingIt) {
  test::TempDir dir;
  EXPECT_THROW(CommandLog((dir.path() / "no" / "such" / "log.jsonl").string()), OutputError);
  // A line that does not fit (a file-size limit stands in for a full disk): logging stops, and the failure names the
  // log. In a child process, so the limit does not outlive the test.
  const auto p = dir.path() / "small.jsonl";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{500, 500};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    CommandLog log(p.string());
    for (int i = 0; i < 20; ++i) log.Line("note", std::string(60, 'x'));
    if (!log.failed()) ::_exit(2);
    try {
      log.ThrowIfFailed();
    } catch (const OutputError& e) {
      ::_exit(std::string(e.what()).rfind(p.string() + ": cannot write the command log", 0) == 0 ? 0 : 3);
    }
    ::_exit(4);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // Every line before the failure is whole; the last may be torn.
  const auto lines = Lines(p);
  ASSERT_GE(lines.size(), 2u);
  for (size_t i = 0; i + 1 < lines.size(); ++i) EXPECT_NO_THROW(nlohmann::json::parse(lines[i])) << lines[i];
}

}  // namespace
}  // namespace grasp::arm
