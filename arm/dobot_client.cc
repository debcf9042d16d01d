#include <grasp/arm/dobot_client.h>

#include <cerrno>
#include <cstdio>
#include <thread>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <grasp/arm/dobot_client_io.h>
#include <grasp/core/io_util.h>

namespace grasp::arm {

CommandLog::CommandLog(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
  if (fd_ < 0) throw OutputError(path, "cannot open the command log for appending", errno);
  // A run killed within its last write() may have left a line without its newline: end it, so that this run's
  // first line does not join it. Every writer appends under an exclusive lock of the file (Append), so what is seen
  // here is whole lines or such a fragment, never another log's line half copied (a write crossing a page boundary
  // makes the file's size visible page by page).
  ::flock(fd_, LOCK_EX);
  struct stat st;
  char last = '\n';
  if (::fstat(fd_, &st) == 0 && st.st_size > 0 && ::pread(fd_, &last, 1, st.st_size - 1) == 1 && last != '\n')
    Write("\n");
  if (fd_ >= 0) ::flock(fd_, LOCK_UN);
}

void CommandLog::ThrowIfFailed() const {
  if (error_) throw OutputError(path_, "cannot write the command log (it ends at the last whole line)", error_);
}

CommandLog::~CommandLog() {
  if (fd_ >= 0) ::close(fd_);
}

void CommandLog::Append(const std::string& line) {
  if (fd_ < 0) return;
  ::flock(fd_, LOCK_EX);
  Write(line);
  if (fd_ >= 0) ::flock(fd_, LOCK_UN);
}

void CommandLog::Write(const std::string& line) {
  ssize_t n;
  do n = ::write(fd_, line.data(), line.size());
  while (n < 0 && errno == EINTR);
  if (n == static_cast<ssize_t>(line.size())) return;
  // A short write (the disk filled up within this line) leaves a torn last line, which readers skip.
  error_ = n < 0 ? errno : ENOSPC;
  ::close(fd_);
  fd_ = -1;
}

void CommandLog::Packet(const char* dir, const arm::Packet& p) {
  if (fd_ < 0) return;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  Append(CommandLogPacketLine(t, dir, CommandName(p.id), Hex(Encode(p))));
}

void CommandLog::Line(const char* dir, const std::string& text) {
  if (fd_ < 0) return;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  Append(CommandLogTextLine(t, dir, text));
}

std::string AlarmName(int bit) {
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02X", bit);
  const std::string h = hex;
  switch (bit) {
    case 0x00:
      return h + " COMMON_RESETTED (the controller was reset)";
    case 0x11:
      return h + " PLAN_INV_CALC (inverse kinematics failed: target out of reach)";
    case 0x12:
      return h + " PLAN_INV_LIMIT (target beyond a joint limit)";
    case 0x15:
      return h + " PLAN_LINE_LIMIT (straight line leaves the workspace)";
    case 0x21:
      return h + " MOVE_INV_CALC (out of reach during a move)";
    case 0x22:
      return h + " MOVE_INV_LIMIT (joint limit during a move)";
    case 0x40:
      return h + " LIMIT_AXIS1_POS";
    case 0x41:
      return h + " LIMIT_AXIS1_NEG";
    case 0x42:
      return h + " LIMIT_AXIS2_POS";
    case 0x43:
      return h + " LIMIT_AXIS2_NEG";
    case 0x44:
      return h + " LIMIT_AXIS3_POS";
    case 0x45:
      return h + " LIMIT_AXIS3_NEG";
    case 0x46:
      return h + " LIMIT_AXIS4_POS";
    case 0x47:
      return h + " LIMIT_AXIS4_NEG";
    case 0x50:
      return h + " LOSE_STEP_AXIS1 (a motor lost steps)";
  }
  return h;
}

DobotClient::DobotClient(SerialPort& port, CommandLog& log, ClientOptions opt) : port_(port), log_(log), opt_(opt) {}

Packet DobotClient::Call(const Packet& request) {
  const bool get = !request.write && !request.queued;
  const int tries = get ? 1 + opt_.get_retries : 1;
  std::string dropped;  // what the decoder threw away meanwhile: says why no valid answer came
  for (int attempt = 0; attempt < tries; ++attempt) {
    if (attempt) log_.Line("note", "no answer to " + CommandName(request.id) + "; asking again");
    port_.Write(Encode(request));
    log_.Packet("tx", request);
    const auto deadline = std::chrono::steady_clock::now() + opt_.answer_timeout;
    while (true) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      const Bytes in = port_.Read(left);
      if (in.empty()) continue;
      Decoder::Result r = decoder_.Feed(in);
      for (const std::string& e : r.errors) {
        log_.Line("error", e);
        if (dropped.empty()) dropped = e;
      }
      for (const Packet& p : r.packets) {
        log_.Packet("rx", p);
        if (p.id == request.id) return p;
        log_.Line("note", "unexpected answer " + CommandName(p.id) + " while waiting for " + CommandName(request.id) +
                              "; ignored");
      }
    }
  }
  throw TimeoutError("no valid answer to " + CommandName(request.id) + " within " +
                     std::to_string(opt_.answer_timeout.count()) + " ms" +
                     (tries > 1 ? " (" + std::to_string(tries) + " tries)" : std::string()) +
                     (dropped.empty() ? std::string() : "; the link garbled bytes: " + dropped));
}

namespace {
void Check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}
}  // namespace

Pose DobotClient::GetPose() { return ParsePose(Call(GetPoseRequest())); }
Alarms DobotClient::GetAlarms() { return ParseAlarms(Call(GetAlarmsStateRequest())); }
void DobotClient::ClearAlarms() { Call(ClearAllAlarmsStateRequest()); }
uint64_t DobotClient::Home() { return ParseQueuedIndex(Call(SetHomeCmdRequest(true))); }
uint64_t DobotClient::Gripper(bool enable, bool grip) {
  return ParseQueuedIndex(Call(SetEndEffectorGripperRequest(enable, grip, true)));
}
uint64_t DobotClient::SuctionCup(bool enable, bool suck) {
  return ParseQueuedIndex(Call(SetEndEffectorSuctionCupRequest(enable, suck, true)));
}
void DobotClient::SetJointParams(const PtpJointParams& p) { Call(SetPtpJointParamsRequest(p, false)); }
void DobotClient::SetCommonParams(const PtpCommonParams& p) { Call(SetPtpCommonParamsRequest(p, false)); }
uint64_t DobotClient::Ptp(const PtpCmd& c) { return ParseQueuedIndex(Call(SetPtpCmdRequest(c, true))); }
uint64_t DobotClient::Wait(uint32_t ms) { return ParseQueuedIndex(Call(SetWaitCmdRequest(ms, true))); }
void DobotClient::StartQueue() { Call(SetQueuedCmdStartExecRequest()); }
void DobotClient::StopQueue() { Call(SetQueuedCmdStopExecRequest()); }
void DobotClient::ForceStopQueue() { Call(SetQueuedCmdForceStopExecRequest()); }
void DobotClient::ClearQueue() { Call(SetQueuedCmdClearRequest()); }
uint64_t DobotClient::CurrentIndex() { return ParseQueuedIndex(Call(GetQueuedCmdCurrentIndexRequest())); }

void DobotClient::WaitForIndex(uint64_t index, std::chrono::milliseconds timeout,
                               const std::function<bool()>& cancelled, std::chrono::milliseconds poll) {
  Check(poll.count() > 0, "WaitForIndex: poll must be positive");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (cancelled && cancelled())
      throw CancelledError("interrupted while waiting for queue index " + std::to_string(index));
    const std::vector<int> alarms = ActiveAlarms(GetAlarms());
    if (!alarms.empty()) {
      std::string names;
      for (int a : alarms) names += (names.empty() ? "" : ", ") + AlarmName(a);
      throw AlarmError("alarm while waiting for queue index " + std::to_string(index) + ": " + names, alarms);
    }
    if (CurrentIndex() >= index) return;
    if (std::chrono::steady_clock::now() > deadline)
      throw TimeoutError("queue index " + std::to_string(index) + " not reached within " +
                         std::to_string(timeout.count()) + " ms");
    std::this_thread::sleep_for(poll);
  }
}

}  // namespace grasp::arm
