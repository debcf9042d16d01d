// A simulated Dobot Magician that answers the serial protocol, modelling the firmware rather than echoing our own
// driver's expectations:
// - a command queue with indices (the first queued command gets index 1; GetQueuedCmdCurrentIndex reports the
//   index of the last finished command), started and stopped by SetQueuedCmdStartExec / StopExec (after the
//   running command) / ForceStopExec (at once, where the arm is) / Clear;
// - moves that take time: a duration from a trapezoidal profile of each joint under SetPTPJointParams' velocity and
//   acceleration times SetPTPCommonParams' ratios (MOVJ), or the tool point a straight line at 200 mm/s times the
//   ratio (MOVL); `time_scale` runs the clock faster than real time;
// - its own kinematics and the firmware's joint limits (J1 ±125°, J2 −5…90°, J3 absolute −15…70°, J4 ±150°;
//   rear arm 135 mm, forearm 147 mm, end offset 60/60 mm): a target out of reach raises PLAN_INV_CALC (0x11), one
//   beyond a joint limit PLAN_INV_LIMIT (0x12), and the queue stops;
// - the gripper's state (enabled, closed) and the suction cup's;
// - the pose it reports off by the arm's repeatability (a fixed error per reached target, up to ~0.2 mm, drawn
//   from the seed and the target, so the same target always reports the same error), and an optional kinematic offset: a mis-homed joint whose sensed angle
//   (what GetPose reports, and where the arm really is) differs from the angle the firmware planned;
// - faults on request: a dropped or corrupted byte in an answer, no answer, an alarm in the middle of a move, the
//   device going away.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <grasp/arm/dobot_protocol.h>

namespace grasp::arm {

enum class FaultKind { kDropByte, kCorruptByte, kNoAnswer, kAlarmInMove, kVanish };

// A fault tied to the n-th SetPTPCmd the arm receives (1-based): its answer loses a byte, has one corrupted, or is
// never sent; or the arm raises an alarm half-way through that move (and stops); or the device goes away when the
// command arrives.
struct Fault {
  FaultKind kind = FaultKind::kNoAnswer;
  int move = 1;
};
// "drop-byte:2", "corrupt-byte:1", "no-answer:3", "alarm-in-move:2", "vanish:1". Throws std::invalid_argument.
Fault ParseFault(const std::string& s);

struct JointOffset {
  int joint = 0;  // 0..3 for J1..J4
  double deg = 0;
};
// "j2=1.5" (or "J2=1.5"): joint J2 sensed 1.5 degrees off the planned angle. Throws std::invalid_argument.
JointOffset ParseJointOffset(const std::string& s);

struct SimArmOptions {
  double time_scale = 1;  // simulated seconds per wall-clock second
  uint64_t seed = 0;
  double repeatability_mm = 0.2;
  std::array<double, 4> joint_offset_deg{0, 0, 0, 0};  // sensed minus planned, per joint (a mis-homed joint)
  std::vector<Fault> faults;
  double linear_speed_mm_s = 200, linear_accel_mm_s2 = 200;
  size_t queue_capacity = 32;
};

// `grasp sim-arm`'s request (its options by the same names): the link, the arm's options, and the faults
// (ParseFault) and mis-homed joints (ParseJointOffset) as text.
struct SimArmRequest {
  std::string link = "dobot.pty";  // symbolic link to the pseudo-terminal's device
  SimArmOptions sim;
  std::vector<std::string> faults, joint_offsets;
  // `sim` with the faults and the joint offsets added. Throws InputError naming the option ("--fault: ...",
  // "--joint-offset: ...").
  SimArmOptions Options() const;
};

// The firmware model, driven by bytes and a clock (seconds of simulated time); no I/O, so tests drive it directly.
class SimArm {
 public:
  explicit SimArm(SimArmOptions opt);
  // Bytes from the host at simulated time `now`; returns the bytes to send back.
  Bytes Receive(const uint8_t* data, size_t n, double now);
  // Runs the queue up to `now`.
  void Advance(double now);
  bool vanished() const { return vanished_; }

  // The arm's true state (for the simulated camera and for tests).
  std::array<double, 4> TrueJointsDeg() const;  // where the arm physically is (planned + offset)
  Pose TruePose() const;                        // of the true joints, without any report error
  bool gripper_closed() const { return gripper_closed_; }
  bool gripper_enabled() const { return gripper_enabled_; }
  uint64_t last_finished_index() const { return last_done_; }
  bool moving() const { return running_.has_value(); }
  std::vector<int> alarms() const;

  // The sim's own kinematics (the firmware's): tool point (mm) and r (deg) of joints (deg; J3 absolute).
  static Pose Forward(const std::array<double, 4>& j);
  // Joints for a tool point; nullopt when out of reach. `within_limits` says whether they respect the limits.
  static std::optional<std::array<double, 4>> Inverse(double x, double y, double z, double r, bool* within_limits);
  static bool WithinLimits(const std::array<double, 4>& j);

 private:
  struct Queued {
    uint64_t index;
    Packet cmd;
    int move_number;  // 1-based count of SetPTPCmd, 0 for other commands
  };
  struct Motion {
    uint64_t index = 0;
    int move_number = 0;
    double t0 = 0, duration = 0;
    bool linear = false;
    bool is_motion = false;  // a move or homing (its end keys the report error)
    std::array<double, 4> j_from{}, j_to{};
    Pose p_from, p_to;
    std::function<void()> on_done;
  };
  Packet Handle(const Packet& p, double now, bool* send);
  bool Start(const Queued& q, double now);  // false: alarm raised, queue stopped
  std::array<double, 4> JointsAt(const Motion& m, double now) const;
  void Raise(int bit);
  Bytes Mangle(Bytes b, FaultKind k) const;
  const Fault* FaultFor(int move, FaultKind k) const;

  SimArmOptions opt_;
  Decoder decoder_;
  std::array<double, 4> joints_{0, 0, 0, 0};  // planned joints (the firmware's belief), degrees
  std::deque<Queued> queue_;
  std::optional<Motion> running_;
  bool exec_ = false, stop_after_current_ = false, vanished_ = false;
  uint64_t next_index_ = 1, last_done_ = 0;
  int moves_received_ = 0;
  uint64_t report_key_ = 0;  // the index of the command whose target the arm reached last (keys the report error)
  std::array<float, 4> joint_vel_{200, 200, 200, 200}, joint_acc_{200, 200, 200, 200};
  float vel_ratio_ = 100, acc_ratio_ = 100;
  bool gripper_enabled_ = false, gripper_closed_ = false, suction_enabled_ = false, sucking_ = false;
  Alarms alarms_{};
  double now_ = 0;
};

// Serves a SimArm on a pseudo-terminal: creates the pty, points `link` (a symlink, replaced if it is one) at its
// device, calls `ready` with the device path, keeps the arm's true state in LINK.state.json (written atomically
// whenever the arm starts or stops moving: {"moving", "last_finished_index", "true_pose": [x, y, z, r],
// "true_joints_deg"}; what a simulated camera renders from), and runs until `stop` becomes true or a vanish fault fires (then the
// pty is closed and the link removed). Throws std::runtime_error when no pty can be made.
void ServeSimArm(const std::string& link, const SimArmOptions& opt, const std::atomic<bool>& stop,
                 const std::function<void(const std::string&)>& ready, SimArm** arm_out = nullptr);

}  // namespace grasp::arm
