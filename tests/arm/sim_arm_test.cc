// The simulated Dobot Magician on a pseudo-terminal, driven through the real client and the execution of a grasp:
// waypoints reached, a mis-homed joint caught at the first waypoint, every injected fault, a timeout and a
// cancellation each ending with the queue stopped, the step and the cause named, and a complete log.
#include <atomic>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <grasp/arm/dobot_client.h>
#include <grasp/arm/calibration_session.h>
#include <grasp/arm/execute.h>
#include <grasp/arm/sim_arm.h>
#include <grasp/kinematics/dobot_kinematics.h>
#include "tests/test_util.h"

namespace grasp::arm {
namespace {

// The sim's own kinematics and calibrate's agree (two implementations of the same published geometry).
TEST(SimArmKinematics, AgreesWithCalibrateAndInverts) {
  for (const std::array<double, 4> j :
       {std::array<double, 4>{0, 0, 0, 0}, {30, 40, 10, -20}, {-80, 10, 50, 100}, {100, 70, -10, 0}}) {
    const Pose p = SimArm::Forward(j);
    const kinematics::DobotPose c =
        kinematics::ForwardKinematics({j[0], j[1], j[2], j[3]}, kinematics::DobotGeometry{});
    EXPECT_NEAR(p.x, c.x_mm, 1e-3);
    EXPECT_NEAR(p.y, c.y_mm, 1e-3);
    EXPECT_NEAR(p.z, c.z_mm, 1e-3);
    EXPECT_NEAR(p.r, c.r_deg, 1e-3);
    bool within = false;
    const auto back = SimArm::Inverse(p.x, p.y, p.z, p.r, &within);
    ASSERT_TRUE(back);
    EXPECT_TRUE(within);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR((*back)[i], j[i], 1e-3);
  }
  EXPECT_FALSE(SimArm::Inverse(600, 0, 0, 0, nullptr));
}

// Direct on the firmware model: queue indices, timing, out-of-reach alarm.
TEST(SimArmModel, QueueIndicesTimeAndAlarms) {
  SimArm arm(SimArmOptions{});
  auto call = [&](const Packet& p, double t) {
    const Bytes b = Encode(p);
    Decoder d;
    const auto r = d.Feed(arm.Receive(b.data(), b.size(), t));
    return r.packets.empty() ? Packet{} : r.packets.front();
  };
  PtpCmd c;
  c.mode = PtpMode::kMovjXyz, c.x = 250, c.y = 50, c.z = 0;
  EXPECT_EQ(ParseQueuedIndex(call(SetPtpCmdRequest(c), 0)), 1u);
  EXPECT_EQ(ParseQueuedIndex(call(GetQueuedCmdCurrentIndexRequest(), 0.1)), 0u);  // not started
  call(SetQueuedCmdStartExecRequest(), 0.1);
  EXPECT_EQ(ParseQueuedIndex(call(GetQueuedCmdCurrentIndexRequest(), 0.15)), 0u);  // moving
  EXPECT_EQ(ParseQueuedIndex(call(GetQueuedCmdCurrentIndexRequest(), 10)), 1u);    // arrived
  const Pose p = ParsePose(call(GetPoseRequest(), 10));
  EXPECT_NEAR(p.x, 250, 0.3);
  EXPECT_NEAR(p.y, 50, 0.3);
  c.x = 500;  // out of reach: PLAN_INV_CALC, the queue stops, the index is never reached
  EXPECT_EQ(ParseQueuedIndex(call(SetPtpCmdRequest(c), 10)), 2u);
  EXPECT_EQ(ActiveAlarms(ParseAlarms(call(GetAlarmsStateRequest(), 11))), std::vector<int>{0x11});
  EXPECT_EQ(ParseQueuedIndex(call(GetQueuedCmdCurrentIndexRequest(), 20)), 1u);
  call(ClearAllAlarmsStateRequest(), 20);
  EXPECT_TRUE(ActiveAlarms(ParseAlarms(call(GetAlarmsStateRequest(), 20))).empty());
}

// A sim-arm served on a pty in a thread, for the length of a test.
class ServedArm {
 public:
  explicit ServedArm(SimArmOptions opt) {
    link_ = (dir_.path() / "dobot.pty").string();
    std::atomic<bool> ready{false};
    thread_ = std::thread([this, opt, &ready]() {
      ServeSimArm(
          link_, opt, stop_, [&](const std::string&) { ready = true; }, &arm_);
    });
    while (!ready) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~ServedArm() {
    stop_ = true;
    thread_.join();
  }
  const std::string& link() const { return link_; }
  std::filesystem::path dir() const { return dir_.path(); }
  SimArm* arm() { return arm_; }

 private:
  test::TempDir dir_;
  std::string link_;
  std::atomic<bool> stop_{false};
  SimArm* arm_ = nullptr;
  std::thread thread_;
};

PlannedGrasp TestGrasp() {
  PlannedGrasp g;
  g.image_id = "test";
  g.index = 0;
  g.fingers_above_table_mm = 3;
  const kinematics::DobotGeometry geo;
  for (const auto& [name, grip, z] : {std::tuple<const char*, const char*, double>{"pre_grasp", "open", 10},
                                      {"grasp", "close", -40},
                                      {"lift", "closed", 10}}) {
    Waypoint w;
    w.name = name, w.gripper = grip;
    w.pose = {240, -60, z, 15};
    w.joints = kinematics::InverseKinematics(w.pose, geo);
    g.waypoints.push_back(w);
  }
  return g;
}

struct ExecRun {
  ExecuteResult result;
  std::vector<nlohmann::json> log;
};

// The answers' deadline is not what most of these tests check: 2 s by default, where 250 ms was missed under load
// (CI of 2026-12-21: a Get asked again, its tx without an rx). The fault cases, which wait out the deadline on
// every garbled or missing answer, pass a shorter one.
ExecRun ExecuteOn(ServedArm& s, ExecuteOptions eo = {}, int answer_timeout_ms = 2000) {
  const std::string log_path = (s.dir() / "log.jsonl").string();
  ExecRun run;
  {
    SerialPort port(s.link());
    CommandLog log(log_path);
    ClientOptions co;
    co.answer_timeout = std::chrono::milliseconds(answer_timeout_ms);
    DobotClient client(port, log, co);
    if (eo.move_timeout_s == ExecuteOptions{}.move_timeout_s) eo.move_timeout_s = 5;
    run.result = Execute(client, TestGrasp(), eo);
  }
  std::ifstream in(log_path);
  for (std::string line; std::getline(in, line);) run.log.push_back(nlohmann::json::parse(line));  // every line whole
  return run;
}

SimArmOptions Fast() {
  SimArmOptions o;
  o.time_scale = 20;
  o.seed = 3;
  return o;
}

TEST(SimArmExecute, ReachesEveryWaypointWithinHalfAMillimetre) {
  ServedArm s(Fast());
  const ExecRun r = ExecuteOn(s);
  ASSERT_TRUE(r.result.ok) << r.result.failed_step << ": " << r.result.cause;
  ASSERT_EQ(r.result.reached.size(), 3u);
  for (const WaypointResult& w : r.result.reached) {
    EXPECT_LT(w.error_mm, 0.5) << w.name;
    EXPECT_GT(w.error_mm, 0.0) << w.name;  // the reported pose carries the arm's repeatability
  }
  EXPECT_TRUE(s.arm()->gripper_closed());
  const Pose t = s.arm()->TruePose();
  EXPECT_NEAR(t.z, 10, 1e-3);
  // Every command and every answer is logged: each command has its answer or is asked again (a note says so; its
  // late answer, if it comes, is logged too), and no answer comes without a command.
  int tx = 0, rx = 0, asked_again = 0;
  for (const auto& l : r.log) {
    tx += l["dir"] == "tx", rx += l["dir"] == "rx";
    asked_again += l["dir"] == "note" && l["text"].get<std::string>().find("asking again") != std::string::npos;
  }
  EXPECT_LE(tx - asked_again, rx);
  EXPECT_LE(rx, tx);
  EXPECT_GT(tx, 10);
}

void ExpectStopped(const ExecRun& r, const std::string& step, const std::string& cause, bool stopped = true) {
  EXPECT_FALSE(r.result.ok);
  EXPECT_EQ(r.result.failed_step, step) << r.result.cause;
  EXPECT_NE(r.result.cause.find(cause), std::string::npos) << r.result.cause;
  EXPECT_EQ(r.result.queue_stopped, stopped) << r.result.cause;
  ASSERT_FALSE(r.log.empty());
  bool error_logged = false, force_stop_answered = false;
  for (const auto& l : r.log) {
    error_logged |= l["dir"] == "error" && l["text"].get<std::string>().find("stopping at " + step) == 0;
    force_stop_answered |= l["dir"] == "rx" && l["cmd"] == "SetQueuedCmdForceStopExec (242)";
  }
  EXPECT_TRUE(error_logged);
  EXPECT_EQ(force_stop_answered, stopped);
}

TEST(SimArmExecute, MisHomedJointIsCaughtAtTheFirstWaypoint) {
  SimArmOptions o = Fast();
  o.joint_offset_deg[1] = 0.8;  // J2 off by 0.8 deg: ~1.9 mm at the tool
  ServedArm s(o);
  const ExecRun r = ExecuteOn(s);
  ExpectStopped(r, "pre_grasp", "mm from the target");
  EXPECT_TRUE(r.result.reached.empty());
}

TEST(SimArmExecute, EveryInjectedFaultStopsTheQueueAndNamesTheStep) {
  const std::vector<std::tuple<std::string, std::string, bool>> cases = {
      {"drop-byte:2", "no valid answer to SetPTPCmd", true},
      {"corrupt-byte:2", "no valid answer to SetPTPCmd", true},
      {"no-answer:2", "no valid answer to SetPTPCmd", true},
      {"alarm-in-move:2", "LOSE_STEP", true},
      {"vanish:2", "went away", false}};
  for (const auto& [fault, cause, stopped] : cases) {
    SCOPED_TRACE(fault);
    SimArmOptions o = Fast();
    o.faults = {ParseFault(fault)};
    ServedArm s(o);
    const ExecRun r = ExecuteOn(s, {}, 1000);
    ExpectStopped(r, "grasp", cause, stopped);
    ASSERT_EQ(r.result.reached.size(), 1u);  // the pre-grasp was reached, the grasp was not
    if (stopped) {
      EXPECT_LT(s.arm()->TruePose().z, 10.001f);  // the arm is no lower than it was told to go
    }
  }
}

TEST(SimArmExecute, TimeoutAndCancellationStopTheQueue) {
  {
    SimArmOptions o = Fast();
    o.time_scale = 1;  // real time: a move of ~1 s cannot finish within 0.2 s
    ServedArm s(o);
    ExecuteOptions eo;
    eo.move_timeout_s = 0.2;
    ExpectStopped(ExecuteOn(s, eo), "pre_grasp", "not reached within");
  }
  {
    SimArmOptions o = Fast();
    o.time_scale = 1;
    ServedArm s(o);
    ExecuteOptions eo;
    const auto t0 = std::chrono::steady_clock::now();
    eo.cancelled = [t0]() { return std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(700); };
    ExpectStopped(ExecuteOn(s, eo), "pre_grasp", "interrupted");
  }
}

TEST(SimArmExecute, AlarmsPresentBeforeTheStartStopItUnlessCleared) {
  ServedArm s(Fast());
  {
    SerialPort port(s.link());
    CommandLog log;
    // The answers' deadline is not what this checks: 2 s instead of the default 300 ms, which a loaded two-core
    // machine missed once (CI check of 2026-12-21, two suites at once: "no valid answer to SetPTPCmd").
    ClientOptions co;
    co.answer_timeout = std::chrono::milliseconds(2000);
    DobotClient c(port, log, co);
    PtpCmd far;
    far.mode = PtpMode::kMovjXyz, far.x = 500;
    c.StartQueue();
    c.Ptp(far);  // out of reach: alarm
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_FALSE(ActiveAlarms(c.GetAlarms()).empty());
  }
  const ExecRun blocked = ExecuteOn(s);
  ExpectStopped(blocked, "start", "alarms present before the start");
  ExecuteOptions eo;
  eo.clear_alarms = true;
  EXPECT_TRUE(ExecuteOn(s, eo).result.ok);
}

// A folder another program fills with numbered frames: each Grab returns a frame newer than any before, the
// highest-numbered one, or times out naming the folder.
TEST(FrameSources, NumberedFramesFolder) {
  test::TempDir t;
  cv::imwrite((t.path() / "frame_000007.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(7, 7, 7)));
  auto src = FolderSource(t.path(), std::chrono::milliseconds(400));
  EXPECT_THROW(src->Grab(0), LinkError);  // frame 7 was there before: not new
  std::thread writer([&]() {
    std::this_thread::sleep_for(std::chrono::milliseconds(80));
    cv::imwrite((t.path() / "frame_000008.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(8, 8, 8)));
    cv::imwrite((t.path() / "frame_000010.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(10, 10, 10)));
  });
  const cv::Mat f = src->Grab(1);
  writer.join();
  ASSERT_FALSE(f.empty());
  EXPECT_TRUE(f.at<cv::Vec3b>(0, 0)[0] == 8 || f.at<cv::Vec3b>(0, 0)[0] == 10);
  try {
    if (f.at<cv::Vec3b>(0, 0)[0] == 8) src->Grab(2);  // frame 10 is still new
    src->Grab(3);
    ADD_FAILURE() << "no new frame, yet no timeout";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find(t.path().string()), std::string::npos) << e.what();
  }
}

TEST(Targets, ChecksNameTheWaypoint) {
  Targets t;
  PlannedGrasp g = TestGrasp();
  EXPECT_TRUE(CheckWaypoints(g, t).empty());
  g.waypoints[1].joints.j2_deg = 95;  // beyond J2's limit, and no longer the stated pose
  g.waypoints[2].pose.z_mm = -60;     // lift below the grasp
  g.fingers_above_table_mm = 0.2;
  const auto p = CheckWaypoints(g, t);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0].rfind("grasp: ", 0), 0u) << p[0];  // J2 beyond its limit
  EXPECT_EQ(p[1].rfind("grasp: ", 0), 0u) << p[1];  // its joints no longer give its pose
  EXPECT_EQ(p[2].rfind("lift: its joints", 0), 0u) << p[2];
  EXPECT_EQ(p[3].rfind("lift: lower than the grasp", 0), 0u) << p[3];
  EXPECT_NE(p[4].find("above the table"), std::string::npos) << p[4];
}

}  // namespace
}  // namespace grasp::arm
