// The Dobot Magician's serial protocol (Dobot Communication Protocol V1.1.x), written from its rules:
//
//   packet  = 0xAA 0xAA | len | id | ctrl | params... | checksum
//   len     = number of payload bytes: id + ctrl + params (so 2 + params)
//   ctrl    = bit 0 rw (1 = write/set, 0 = read/get), bit 1 isQueued (1 = the command joins the arm's queue)
//   params  = little-endian: uint8, uint32, uint64, float32 (IEEE 754)
//   checksum= two's complement of the byte sum of id, ctrl and params: (256 - sum % 256) % 256
// The arm answers each command with a packet of the same id and ctrl; a queued command's answer carries the
// uint64 index the command got in the queue, a get command's answer its values.
//
// This header holds the packet codec (encoding, a streaming decoder that survives garbage, truncation and bad
// checksums; a length byte of 0xAA, which no command has, is read as a header that starts one byte later) and the typed parameters of the commands the toolkit uses. No I/O here: see serial_port.h and
// dobot_client.h.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <optional>
#include <string>
#include <vector>

namespace grasp::arm {

using Bytes = std::vector<uint8_t>;

enum class CommandId : uint8_t {
  kGetPose = 10,
  kGetAlarmsState = 20,
  kClearAllAlarmsState = 21,
  kSetHomeCmd = 31,
  kSetEndEffectorSuctionCup = 62,
  kSetEndEffectorGripper = 63,
  kSetPtpJointParams = 80,
  kSetPtpCommonParams = 83,
  kSetPtpCmd = 84,
  kSetWaitCmd = 110,
  kSetQueuedCmdStartExec = 240,
  kSetQueuedCmdStopExec = 241,
  kSetQueuedCmdForceStopExec = 242,
  kSetQueuedCmdClear = 245,
  kGetQueuedCmdCurrentIndex = 246,
};
// "GetPose (10)" etc.; "command 77" for an id the toolkit does not know.
std::string CommandName(uint8_t id);

// PTP modes of SetPTPCmd (the protocol's numbering).
enum class PtpMode : uint8_t {
  kJumpXyz = 0,
  kMovjXyz = 1,
  kMovlXyz = 2,
  kJumpAngle = 3,
  kMovjAngle = 4,
  kMovlAngle = 5,
};

struct Packet {
  uint8_t id = 0;
  bool write = false;   // ctrl bit 0
  bool queued = false;  // ctrl bit 1
  Bytes params;
  uint8_t ctrl() const { return static_cast<uint8_t>((write ? 1 : 0) | (queued ? 2 : 0)); }
  bool operator==(const Packet& o) const {
    return id == o.id && write == o.write && queued == o.queued && params == o.params;
  }
};

// The protocol's checksum over id, ctrl and params.
uint8_t Checksum(const Bytes& payload);
// Header, length, payload and checksum. Throws std::invalid_argument when the params exceed 253 bytes.
Bytes Encode(const Packet& p);
// "AA AA 02 0A 00 F6".
std::string Hex(const Bytes& b);

// A streaming decoder: feed it bytes as they arrive; it returns every complete valid packet and reports what it
// dropped. It resynchronises on the next 0xAA 0xAA after garbage, a bad checksum or an impossible length, so a
// dropped or corrupted byte costs one packet, never the link.
class Decoder {
 public:
  struct Result {
    std::vector<Packet> packets;
    std::vector<std::string> errors;  // "bad checksum (got 0x12, expected 0x34) in AA AA ...", "skipped 3 bytes"
  };
  Result Feed(const uint8_t* data, size_t n);
  Result Feed(const Bytes& b) { return Feed(b.data(), b.size()); }
  size_t pending() const { return buf_.size(); }  // bytes of an incomplete packet kept for the next Feed
  void Reset() { buf_.clear(); }

 private:
  Bytes buf_;
};

// Decodes exactly one packet from `b` (no leading or trailing bytes). Throws std::invalid_argument naming what is
// wrong (short, no header, bad length, bad checksum, trailing bytes).
Packet DecodeOne(const Bytes& b);

// Little-endian parameter writing and reading.
class ParamWriter {
 public:
  ParamWriter& U8(uint8_t v);
  ParamWriter& U32(uint32_t v);
  ParamWriter& U64(uint64_t v);
  ParamWriter& F32(float v);
  Bytes bytes() const { return b_; }

 private:
  Bytes b_;
};
class ParamReader {
 public:
  ParamReader(const Bytes& b, std::string what) : b_(b), what_(std::move(what)) {}
  // Each throws std::invalid_argument ("GetPose answer: 28 bytes, expected 32") when too few bytes are left.
  uint8_t U8();
  uint32_t U32();
  uint64_t U64();
  float F32();
  void End() const;  // throws when bytes are left over

 private:
  void Need(size_t n) const;
  const Bytes& b_;
  std::string what_;
  size_t at_ = 0;
};

// ---- The commands: requests the client sends, and the answers' parameters. ----

struct Pose {
  float x = 0, y = 0, z = 0, r = 0;         // mm, mm, mm, degrees (tool rotation in the base frame)
  std::array<float, 4> joints{0, 0, 0, 0};  // J1..J4 degrees (J3 in the firmware's absolute convention)
};
struct PtpJointParams {
  std::array<float, 4> velocity{200, 200, 200, 200};      // degrees/s per joint
  std::array<float, 4> acceleration{200, 200, 200, 200};  // degrees/s^2 per joint
};
struct PtpCommonParams {
  float velocity_ratio = 100, acceleration_ratio = 100;  // percent
};
struct PtpCmd {
  PtpMode mode = PtpMode::kMovjXyz;
  float x = 0, y = 0, z = 0, r = 0;  // mm and degrees, or J1..J4 in degrees for the *Angle modes
};
using Alarms = std::array<uint8_t, 16>;  // 128 alarm bits, bit k of byte k / 8 ... as the protocol lists them

Packet GetPoseRequest();
Packet GetAlarmsStateRequest();
Packet ClearAllAlarmsStateRequest();
Packet SetHomeCmdRequest(bool queued = true);
Packet SetEndEffectorSuctionCupRequest(bool enable, bool suck, bool queued = true);
Packet SetEndEffectorGripperRequest(bool enable, bool grip, bool queued = true);
Packet SetPtpJointParamsRequest(const PtpJointParams& p, bool queued = false);
Packet SetPtpCommonParamsRequest(const PtpCommonParams& p, bool queued = false);
Packet SetPtpCmdRequest(const PtpCmd& c, bool queued = true);
Packet SetWaitCmdRequest(uint32_t ms, bool queued = true);
Packet SetQueuedCmdStartExecRequest();
Packet SetQueuedCmdStopExecRequest();
Packet SetQueuedCmdForceStopExecRequest();
Packet SetQueuedCmdClearRequest();
Packet GetQueuedCmdCurrentIndexRequest();

// Answers (what the arm sends back). Each throws std::invalid_argument when the params have the wrong size.
Pose ParsePose(const Packet& answer);
Alarms ParseAlarms(const Packet& answer);
uint64_t ParseQueuedIndex(const Packet& answer);  // a queued command's answer, or GetQueuedCmdCurrentIndex's
// The indices of the alarm bits that are set.
std::vector<int> ActiveAlarms(const Alarms& a);

// Parsing the requests (the simulated arm's side).
PtpCmd ParsePtpCmd(const Packet& request);
PtpJointParams ParsePtpJointParams(const Packet& request);
PtpCommonParams ParsePtpCommonParams(const Packet& request);
uint32_t ParseWaitMs(const Packet& request);
// (enable, on) of SetEndEffectorSuctionCup / SetEndEffectorGripper.
std::pair<bool, bool> ParseEndEffector(const Packet& request);

// Answers (the simulated arm's side).
Packet PoseAnswer(const Pose& p);
Packet AlarmsAnswer(const Alarms& a);
Packet IndexAnswer(const Packet& request, uint64_t index);  // same id and ctrl as the request
Packet EmptyAnswer(const Packet& request);                  // same id and ctrl, no params

}  // namespace grasp::arm
