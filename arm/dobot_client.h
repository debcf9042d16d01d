// A Dobot Magician over a serial link: typed commands, answers matched by command id, timeouts, and a JSON-lines
// log of every packet sent and received (and of every byte the decoder had to throw away).
//
// Get commands (GetPose, GetAlarmsState, GetQueuedCmdCurrentIndex) are resent when no answer arrives in time:
// asking again changes nothing. Commands that move or queue something are never resent: the arm may have taken
// the first one (only its answer was lost), and a second copy would queue the move twice; a lost answer there is
// a TimeoutError for the caller, who stops the queue.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include <grasp/arm/dobot_protocol.h>
#include <grasp/arm/serial_port.h>

namespace grasp::arm {

// No (valid) answer within the time allowed; the message names the command.
class TimeoutError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One JSON object per line: {"t": seconds since the log opened, "dir": "tx"|"rx"|"error"|"note", "cmd": name,
// "hex": the packet's bytes, "text": for errors and notes}.
//
// The log is appended to, not rewritten atomically like every other output: it is the record of what was sent up to
// the moment a run stops, however it stops, and rewriting it whole at every packet would cost O(n^2). Each line goes
// to the file in one write() on a descriptor opened with O_APPEND, so a killed run leaves every line before the last
// complete, and two runs appending to one log interleave whole lines. A kill in the middle of that write() can still
// leave the last line without its newline; the next run to open the log ends that fragment with one first, so the
// runs' lines stay apart, and a reader skips a line that is not a whole JSON object (docs/formats.md).
// A line that cannot be written (a full disk) does not stop the arm: logging stops there, and the command reports it
// once the arm has stopped (ThrowIfFailed: exit 1 naming the log).
class CommandLog {
 public:
  CommandLog() = default;                        // logs nothing
  explicit CommandLog(const std::string& path);  // throws OutputError naming `path` when it cannot be opened
  ~CommandLog();
  CommandLog(const CommandLog&) = delete;
  CommandLog& operator=(const CommandLog&) = delete;
  void Packet(const char* dir, const arm::Packet& p);
  void Line(const char* dir, const std::string& text);
  bool enabled() const { return fd_ >= 0; }
  bool failed() const { return error_ != 0; }
  // Throws OutputError naming the log and the reason when a line could not be written.
  void ThrowIfFailed() const;

 private:
  void Append(const std::string& line);  // under an exclusive lock of the file (flock)
  void Write(const std::string& line);   // one write(); a short one closes the log with its error
  std::string path_;
  int fd_ = -1, error_ = 0;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

struct ClientOptions {
  std::chrono::milliseconds answer_timeout{300};
  int get_retries = 2;  // extra tries of a get command
  // The defaults with answers awaited `ms` milliseconds (the arm commands' --answer-timeout-ms), whole ms.
  static ClientOptions WithAnswerTimeout(double ms) {
    ClientOptions co;
    co.answer_timeout = std::chrono::milliseconds(static_cast<long>(ms));
    return co;
  }
};

class DobotClient {
 public:
  DobotClient(SerialPort& port, CommandLog& log, ClientOptions opt = {});

  // Sends `request` and returns its answer (same id). Throws TimeoutError, LinkError.
  Packet Call(const Packet& request);

  Pose GetPose();
  Alarms GetAlarms();
  void ClearAlarms();
  uint64_t Home();  // queued; returns its queue index
  uint64_t Gripper(bool enable, bool grip);
  uint64_t SuctionCup(bool enable, bool suck);
  void SetJointParams(const PtpJointParams& p);
  void SetCommonParams(const PtpCommonParams& p);
  uint64_t Ptp(const PtpCmd& c);  // queued
  uint64_t Wait(uint32_t ms);     // queued
  void StartQueue();
  void StopQueue();
  void ForceStopQueue();
  void ClearQueue();
  uint64_t CurrentIndex();

  // Polls the queue's current index until it reaches `index` (the command with that index has finished), checking
  // the alarms on every poll. `cancelled` is asked between polls (Ctrl-C). Returns normally when reached; throws
  // TimeoutError when `timeout` runs out, AlarmError on an alarm, CancelledError when cancelled.
  void WaitForIndex(uint64_t index, std::chrono::milliseconds timeout, const std::function<bool()>& cancelled = {},
                    std::chrono::milliseconds poll = std::chrono::milliseconds(20));

  CommandLog& log() { return log_; }

 private:
  SerialPort& port_;
  CommandLog& log_;
  ClientOptions opt_;
  Decoder decoder_;
};

class AlarmError : public std::runtime_error {
 public:
  AlarmError(const std::string& m, std::vector<int> alarms) : std::runtime_error(m), alarms(std::move(alarms)) {}
  std::vector<int> alarms;
};
class CancelledError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An arm on a serial device with its packet log, opened together: the client keeps references to the port and
// the log, so the three live and die together (not movable). The log is created first.
struct ArmLink {
  ArmLink(const std::string& device, const std::string& log_path, const ClientOptions& opt = {})
      : log(log_path), port(device), client(port, log, opt) {}
  ArmLink(const ArmLink&) = delete;
  ArmLink& operator=(const ArmLink&) = delete;
  CommandLog log;
  SerialPort port;
  DobotClient client;
};

// "0x11 PLAN_INV_CALC (inverse kinematics: out of reach)" for the alarm bits the toolkit knows, else "0x..".
std::string AlarmName(int bit);

}  // namespace grasp::arm
