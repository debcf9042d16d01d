#include <grasp/core/math.h>
#include <grasp/arm/sim_arm.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <grasp/core/io_util.h>

namespace grasp::arm {

namespace {

// The firmware's geometry and limits (the community figures; see kinematics/dobot_kinematics.h for the sources).
constexpr double kRear = 135, kFore = 147, kEndX = 60, kEndZ = 60;
constexpr double kLo[4] = {-125, -5, -15, -150}, kHi[4] = {125, 90, 70, 150};
constexpr std::array<double, 4> kHomeJoints = {0, 0, 0, 0};

// Trapezoidal profile: time to cover `d` at top speed v and acceleration a, and the covered fraction at time t.
double TrapezoidTime(double d, double v, double a) {
  if (d <= 0) return 0;
  return d >= v * v / a ? d / v + v / a : 2 * std::sqrt(d / a);
}
// Where along its path a move is at time t of its duration T (the duration comes from TrapezoidTime): a smooth
// s-curve 3s^2 - 2s^3 stands in for the firmware's velocity profile (same start and end, zero speed at both).
double MoveFraction(double t, double T) {
  if (T <= 0) return 1;
  const double s = std::clamp(t / T, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

}  // namespace

JointOffset ParseJointOffset(const std::string& s) {
  const size_t eq = s.find('=');
  JointOffset o;
  o.joint = -1;
  if (eq == 2 && (s[0] == 'j' || s[0] == 'J') && s[1] >= '1' && s[1] <= '4') {
    o.joint = s[1] - '1';
    try {
      o.deg = std::stod(s.substr(3));
    } catch (const std::exception&) {
      o.joint = -1;
    }
  }
  if (o.joint < 0 || !std::isfinite(o.deg))
    throw std::invalid_argument("\"" + s + "\" is not JOINT=DEG with JOINT j1..j4");
  return o;
}

SimArmOptions SimArmRequest::Options() const {
  SimArmOptions so = sim;
  for (const std::string& f : faults) {
    try {
      so.faults.push_back(ParseFault(f));
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--fault: ") + e.what());
    }
  }
  for (const std::string& s : joint_offsets) {
    try {
      const JointOffset j = ParseJointOffset(s);
      so.joint_offset_deg[j.joint] = j.deg;
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--joint-offset: ") + e.what());
    }
  }
  return so;
}

Fault ParseFault(const std::string& s) {
  const size_t colon = s.find(':');
  if (colon == std::string::npos) throw std::invalid_argument("fault \"" + s + "\": expected KIND:N");
  const std::string k = s.substr(0, colon);
  Fault f;
  if (k == "drop-byte")
    f.kind = FaultKind::kDropByte;
  else if (k == "corrupt-byte")
    f.kind = FaultKind::kCorruptByte;
  else if (k == "no-answer")
    f.kind = FaultKind::kNoAnswer;
  else if (k == "alarm-in-move")
    f.kind = FaultKind::kAlarmInMove;
  else if (k == "vanish")
    f.kind = FaultKind::kVanish;
  else
    throw std::invalid_argument("fault \"" + s +
                                "\": kind must be drop-byte, corrupt-byte, no-answer, alarm-in-move or vanish");
  try {
    size_t used = 0;
    f.move = std::stoi(s.substr(colon + 1), &used);
    if (used != s.size() - colon - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw std::invalid_argument("fault \"" + s + "\": N must be an integer (the N-th SetPTPCmd, from 1)");
  }
  if (f.move < 1) throw std::invalid_argument("fault \"" + s + "\": N must be at least 1");
  return f;
}

SimArm::SimArm(SimArmOptions opt) : opt_(std::move(opt)) {
  if (!(opt_.time_scale > 0)) throw std::invalid_argument("time_scale must be positive");
}

Pose SimArm::Forward(const std::array<double, 4>& j) {
  const double reach = kRear * std::sin(j[1] * kDeg) + kFore * std::cos(j[2] * kDeg) + kEndX;
  Pose p;
  p.x = static_cast<float>(reach * std::cos(j[0] * kDeg));
  p.y = static_cast<float>(reach * std::sin(j[0] * kDeg));
  p.z = static_cast<float>(kRear * std::cos(j[1] * kDeg) - kFore * std::sin(j[2] * kDeg) - kEndZ);
  p.r = static_cast<float>(j[0] + j[3]);
  for (int i = 0; i < 4; ++i) p.joints[i] = static_cast<float>(j[i]);
  return p;
}

bool SimArm::WithinLimits(const std::array<double, 4>& j) {
  for (int i = 0; i < 4; ++i)
    if (j[i] < kLo[i] - 1e-6 || j[i] > kHi[i] + 1e-6) return false;
  return true;
}

std::optional<std::array<double, 4>> SimArm::Inverse(double x, double y, double z, double r, bool* within) {
  const double j1 = std::atan2(y, x);
  const double a = std::hypot(x, y) - kEndX, b = z + kEndZ;
  const double d = std::hypot(a, b);
  if (d > kRear + kFore || d < std::fabs(kRear - kFore) || d < 1e-9) return std::nullopt;
  const double phi = std::atan2(a, b);  // from the vertical, like J2
  const double alpha = std::acos(std::clamp((kRear * kRear + d * d - kFore * kFore) / (2 * kRear * d), -1.0, 1.0));
  const double j2 = phi - alpha;  // elbow up
  const double j3 = std::atan2(-(b - kRear * std::cos(j2)), a - kRear * std::sin(j2));
  std::array<double, 4> j = {j1 / kDeg, j2 / kDeg, j3 / kDeg, r - j1 / kDeg};
  // J4 in (-180, 180].
  while (j[3] > 180) j[3] -= 360;
  while (j[3] <= -180) j[3] += 360;
  if (within) *within = WithinLimits(j);
  return j;
}

std::array<double, 4> SimArm::TrueJointsDeg() const {
  std::array<double, 4> j = running_ ? JointsAt(*running_, now_) : joints_;
  for (int i = 0; i < 4; ++i) j[i] += opt_.joint_offset_deg[i];
  return j;
}

Pose SimArm::TruePose() const { return Forward(TrueJointsDeg()); }

std::vector<int> SimArm::alarms() const { return ActiveAlarms(alarms_); }

void SimArm::Raise(int bit) { alarms_[bit / 8] |= static_cast<uint8_t>(1u << (bit % 8)); }

const Fault* SimArm::FaultFor(int move, FaultKind k) const {
  for (const Fault& f : opt_.faults)
    if (f.kind == k && f.move == move) return &f;
  return nullptr;
}

Bytes SimArm::Mangle(Bytes b, FaultKind k) const {
  if (b.size() < 5) return b;
  if (k == FaultKind::kDropByte) b.erase(b.begin() + 4);  // a byte of the payload lost on the wire
  if (k == FaultKind::kCorruptByte) b[b.size() / 2] ^= 0x5A;
  return b;
}

std::array<double, 4> SimArm::JointsAt(const Motion& m, double now) const {
  const double s = MoveFraction(now - m.t0, m.duration);
  if (!m.linear) {
    std::array<double, 4> j;
    for (int i = 0; i < 4; ++i) j[i] = m.j_from[i] + s * (m.j_to[i] - m.j_from[i]);
    return j;
  }
  const double x = m.p_from.x + s * (m.p_to.x - m.p_from.x), y = m.p_from.y + s * (m.p_to.y - m.p_from.y);
  const double z = m.p_from.z + s * (m.p_to.z - m.p_from.z), r = m.p_from.r + s * (m.p_to.r - m.p_from.r);
  const auto j = Inverse(x, y, z, r, nullptr);
  return j ? *j : m.j_from;  // the line was checked when the move started
}

bool SimArm::Start(const Queued& q, double now) {
  Motion m;
  m.index = q.index;
  m.move_number = q.move_number;
  m.t0 = now;
  m.j_from = joints_;
  m.j_to = joints_;
  const auto id = static_cast<CommandId>(q.cmd.id);
  const double vr = vel_ratio_ / 100.0, ar = acc_ratio_ / 100.0;
  auto joint_move_time = [&](const std::array<double, 4>& from, const std::array<double, 4>& to) {
    double t = 0;
    for (int i = 0; i < 4; ++i)
      t = std::max(t, TrapezoidTime(std::fabs(to[i] - from[i]), std::max(1e-3, joint_vel_[i] * vr),
                                    std::max(1e-3, joint_acc_[i] * ar)));
    return t;
  };
  switch (id) {
    case CommandId::kSetPtpCmd: {
      const PtpCmd c = ParsePtpCmd(q.cmd);
      const bool angle =
          c.mode == PtpMode::kJumpAngle || c.mode == PtpMode::kMovjAngle || c.mode == PtpMode::kMovlAngle;
      std::array<double, 4> target;
      if (angle) {
        target = {c.x, c.y, c.z, c.r};
        if (!WithinLimits(target)) {
          Raise(0x12);
          return false;
        }
      } else {
        bool within = false;
        const auto j = Inverse(c.x, c.y, c.z, c.r, &within);
        if (!j) {
          Raise(0x11);
          return false;
        }
        if (!within) {
          Raise(0x12);
          return false;
        }
        target = *j;
      }
      m.j_to = target;
      m.is_motion = true;
      m.linear = c.mode == PtpMode::kMovlXyz || c.mode == PtpMode::kMovlAngle;
      if (m.linear) {
        m.p_from = Forward(joints_);
        m.p_to = Forward(target);
        for (int k = 1; k < 20; ++k) {  // the straight line must stay in reach and within the limits
          const double s = k / 20.0;
          bool within = false;
          const auto j =
              Inverse(m.p_from.x + s * (m.p_to.x - m.p_from.x), m.p_from.y + s * (m.p_to.y - m.p_from.y),
                      m.p_from.z + s * (m.p_to.z - m.p_from.z), m.p_from.r + s * (m.p_to.r - m.p_from.r), &within);
          if (!j || !within) {
            Raise(0x15);
            return false;
          }
        }
        const double dist = std::sqrt(std::pow(m.p_to.x - m.p_from.x, 2) + std::pow(m.p_to.y - m.p_from.y, 2) +
                                      std::pow(m.p_to.z - m.p_from.z, 2));
        m.duration = std::max(TrapezoidTime(dist, opt_.linear_speed_mm_s * vr, opt_.linear_accel_mm_s2 * ar),
                              joint_move_time({0, 0, 0, m.j_from[3]}, {0, 0, 0, m.j_to[3]}));
      } else {
        m.duration = joint_move_time(m.j_from, m.j_to);
      }
      break;
    }
    case CommandId::kSetHomeCmd:
      m.j_to = kHomeJoints;
      m.is_motion = true;
      m.duration = joint_move_time(m.j_from, m.j_to) + 1.0;  // homing also seeks the switches
      break;
    case CommandId::kSetEndEffectorGripper: {
      const auto [enable, grip] = ParseEndEffector(q.cmd);
      m.duration = 0.5;
      m.on_done = [this, enable = enable, grip = grip]() {
        gripper_enabled_ = enable, gripper_closed_ = enable && grip;
      };
      break;
    }
    case CommandId::kSetEndEffectorSuctionCup: {
      const auto [enable, suck] = ParseEndEffector(q.cmd);
      m.duration = 0.2;
      m.on_done = [this, enable = enable, suck = suck]() { suction_enabled_ = enable, sucking_ = enable && suck; };
      break;
    }
    case CommandId::kSetWaitCmd:
      m.duration = ParseWaitMs(q.cmd) / 1000.0;
      break;
    case CommandId::kSetPtpJointParams: {
      const PtpJointParams p = ParsePtpJointParams(q.cmd);
      m.on_done = [this, p]() { joint_vel_ = p.velocity, joint_acc_ = p.acceleration; };
      break;
    }
    case CommandId::kSetPtpCommonParams: {
      const PtpCommonParams p = ParsePtpCommonParams(q.cmd);
      m.on_done = [this, p]() { vel_ratio_ = p.velocity_ratio, acc_ratio_ = p.acceleration_ratio; };
      break;
    }
    default:
      break;
  }
  running_ = m;
  return true;
}

void SimArm::Advance(double now) {
  now_ = std::max(now_, now);
  while (true) {
    if (running_) {
      Motion& m = *running_;
      // An injected alarm half-way through this move: the arm stops where it is.
      if (m.move_number && FaultFor(m.move_number, FaultKind::kAlarmInMove) && now_ >= m.t0 + 0.5 * m.duration &&
          m.duration > 0) {
        joints_ = JointsAt(m, m.t0 + 0.5 * m.duration);
        running_.reset();
        Raise(0x50);
        exec_ = false;
        return;
      }
      if (now_ < m.t0 + m.duration) return;
      joints_ = m.j_to;
      if (m.on_done) m.on_done();
      last_done_ = m.index;
      if (m.is_motion) {  // the report error belongs to the target: the same target, the same error
        uint64_t h = 1469598103934665603ull;
        for (double v : m.j_to) h = (h ^ static_cast<uint64_t>(std::llround(v * 1e4) + (1ll << 40))) * 1099511628211ull;
        report_key_ = h;
      }
      const double t_end = m.t0 + m.duration;
      running_.reset();
      if (stop_after_current_) {
        exec_ = false, stop_after_current_ = false;
        return;
      }
      if (queue_.empty()) return;
      // The next command starts where the last one ended.
      if (!exec_) return;
      Queued q = queue_.front();
      queue_.pop_front();
      if (!Start(q, t_end)) {
        exec_ = false;
        return;
      }
      continue;
    }
    if (!exec_ || queue_.empty()) return;
    Queued q = queue_.front();
    queue_.pop_front();
    if (!Start(q, now_)) {
      exec_ = false;
      return;
    }
  }
}

}  // namespace grasp::arm
