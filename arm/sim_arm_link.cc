// The simulated arm's side of the link (sim_arm.h): the protocol's commands answered (SimArm::Handle), bytes in and
// out (SimArm::Receive), and the pseudo-terminal it is served on (ServeSimArm); the arm's motion is in sim_arm.cc.
#include <grasp/arm/sim_arm.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <grasp/arm/serial_port.h>
#include <grasp/arm/sim_arm_io.h>
#include <grasp/core/io_util.h>

namespace grasp::arm {

Packet SimArm::Handle(const Packet& p, double now, bool* send) {
  *send = true;
  const auto id = static_cast<CommandId>(p.id);
  auto enqueue = [&](int move_number) {
    const uint64_t index = next_index_++;
    queue_.push_back({index, p, move_number});
    Advance(now);
    return IndexAnswer(p, index);
  };
  switch (id) {
    case CommandId::kGetPose: {
      const std::array<double, 4> sensed = TrueJointsDeg();
      Pose pose = Forward(sensed);
      // The arm's repeatability: a fixed error for each reached target.
      std::mt19937_64 rng(opt_.seed * 0x9E3779B97F4A7C15ull + report_key_);
      std::normal_distribution<double> n(0, opt_.repeatability_mm / 3);
      pose.x += static_cast<float>(n(rng)), pose.y += static_cast<float>(n(rng)), pose.z += static_cast<float>(n(rng));
      return PoseAnswer(pose);
    }
    case CommandId::kGetAlarmsState:
      return AlarmsAnswer(alarms_);
    case CommandId::kClearAllAlarmsState:
      alarms_ = {};
      return EmptyAnswer(p);
    case CommandId::kGetQueuedCmdCurrentIndex:
      return IndexAnswer(p, last_done_);
    case CommandId::kSetQueuedCmdStartExec:
      exec_ = true, stop_after_current_ = false;
      Advance(now);
      return EmptyAnswer(p);
    case CommandId::kSetQueuedCmdStopExec:
      if (running_)
        stop_after_current_ = true;
      else
        exec_ = false;
      return EmptyAnswer(p);
    case CommandId::kSetQueuedCmdForceStopExec:
      if (running_) {
        joints_ = JointsAt(*running_, now_);
        running_.reset();
      }
      exec_ = false, stop_after_current_ = false;
      return EmptyAnswer(p);
    case CommandId::kSetQueuedCmdClear:
      queue_.clear();
      return EmptyAnswer(p);
    case CommandId::kSetPtpCmd: {
      ParsePtpCmd(p);  // a malformed move is not queued (throws; the caller drops the packet)
      const int n = ++moves_received_;
      if (FaultFor(n, FaultKind::kVanish)) {
        vanished_ = true;
        *send = false;
        return p;
      }
      if (!p.queued) {  // executed at once: queued at the front
        const uint64_t index = next_index_++;
        queue_.push_front({index, p, n});
        Advance(now);
        return EmptyAnswer(p);
      }
      return enqueue(n);
    }
    case CommandId::kSetHomeCmd:
    case CommandId::kSetEndEffectorGripper:
    case CommandId::kSetEndEffectorSuctionCup:
    case CommandId::kSetWaitCmd:
    case CommandId::kSetPtpJointParams:
    case CommandId::kSetPtpCommonParams:
      if (p.queued) return enqueue(0);
      // Not queued: applied at once.
      if (id == CommandId::kSetPtpJointParams) {
        const PtpJointParams j = ParsePtpJointParams(p);
        joint_vel_ = j.velocity, joint_acc_ = j.acceleration;
      } else if (id == CommandId::kSetPtpCommonParams) {
        const PtpCommonParams c = ParsePtpCommonParams(p);
        vel_ratio_ = c.velocity_ratio, acc_ratio_ = c.acceleration_ratio;
      } else if (id == CommandId::kSetEndEffectorGripper) {
        const auto [e, g] = ParseEndEffector(p);
        gripper_enabled_ = e, gripper_closed_ = e && g;
      } else if (id == CommandId::kSetEndEffectorSuctionCup) {
        const auto [e, s] = ParseEndEffector(p);
        suction_enabled_ = e, sucking_ = e && s;
      }
      return EmptyAnswer(p);
  }
  *send = false;  // a command this firmware model does not know: no answer
  return p;
}

Bytes SimArm::Receive(const uint8_t* data, size_t n, double now) {
  Advance(now);
  Bytes out;
  if (vanished_) return out;
  for (const Packet& p : decoder_.Feed(data, n).packets) {
    bool send = true;
    Packet answer;
    try {
      answer = Handle(p, now, &send);
    } catch (const std::invalid_argument&) {
      continue;  // malformed parameters: the firmware ignores the packet
    }
    if (vanished_) return out;
    if (!send) continue;
    Bytes b = Encode(answer);
    if (static_cast<CommandId>(p.id) == CommandId::kSetPtpCmd) {
      const int m = moves_received_;
      if (FaultFor(m, FaultKind::kNoAnswer)) continue;
      if (FaultFor(m, FaultKind::kDropByte)) b = Mangle(b, FaultKind::kDropByte);
      if (FaultFor(m, FaultKind::kCorruptByte)) b = Mangle(b, FaultKind::kCorruptByte);
    }
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

void ServeSimArm(const std::string& link, const SimArmOptions& opt, const std::atomic<bool>& stop,
                 const std::function<void(const std::string&)>& ready, SimArm** arm_out) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0)
    throw std::runtime_error(std::string("cannot create a pseudo-terminal (") + std::strerror(errno) + ")");
  const std::string dev = ptsname(master);
  // Our own handle on the device side keeps the pty alive between clients, and sets it raw before any client.
  const int slave = ::open(dev.c_str(), O_RDWR | O_NOCTTY);
  if (slave < 0 || !ConfigureRaw(slave, 115200) || !ConfigureRaw(master, 115200)) {
    ::close(master);
    throw std::runtime_error(dev + ": cannot configure the pseudo-terminal");
  }
  if (!link.empty()) {
    struct stat st;
    if (lstat(link.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode)) {
        ::close(slave), ::close(master);
        throw std::runtime_error(link + ": exists and is not a symbolic link; not replaced");
      }
      ::unlink(link.c_str());
    }
    if (symlink(dev.c_str(), link.c_str()) != 0) {
      ::close(slave), ::close(master);
      throw std::runtime_error(link + ": cannot create the link (" + std::strerror(errno) + ")");
    }
  }
  SimArm arm(opt);
  if (arm_out) *arm_out = &arm;
  if (ready) ready(link.empty() ? dev : link);
  const auto t0 = std::chrono::steady_clock::now();
  auto sim_now = [&]() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * opt.time_scale;
  };
  uint8_t buf[512];
  const std::string state_path = link + ".state.json";
  bool was_moving = false, first = true;
  uint64_t written_index = 0;
  while (!stop.load()) {
    pollfd p{master, POLLIN, 0};
    const int r = ::poll(&p, 1, 2);
    if (r > 0 && (p.revents & POLLIN)) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n > 0) {
        const Bytes out = arm.Receive(buf, static_cast<size_t>(n), sim_now());
        size_t done = 0;
        while (done < out.size()) {
          const ssize_t w = ::write(master, out.data() + done, out.size() - done);
          if (w <= 0) break;
          done += static_cast<size_t>(w);
        }
      }
    }
    arm.Advance(sim_now());
    if (arm.vanished()) break;
    // The true state for a simulated camera, whenever the arm starts or stops moving.
    const bool moving = arm.moving();
    if (!link.empty() && (moving != was_moving || arm.last_finished_index() != written_index || first)) {
      WriteFileAtomic(state_path, SimArmStateText(arm));
      was_moving = moving, written_index = arm.last_finished_index(), first = false;
    }
  }
  if (!link.empty()) ::unlink(state_path.c_str());
  if (arm_out) *arm_out = nullptr;
  ::close(slave);
  ::close(master);
  if (!link.empty()) ::unlink(link.c_str());
}

}  // namespace grasp::arm
