#include <grasp/arm/dobot_protocol.h>

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace grasp::arm {

namespace {

constexpr uint8_t kHeader = 0xAA;
constexpr size_t kMaxParams = 253;  // len is one byte and counts id + ctrl

Packet Make(CommandId id, bool write, bool queued, Bytes params = {}) {
  Packet p;
  p.id = static_cast<uint8_t>(id);
  p.write = write;
  p.queued = queued;
  p.params = std::move(params);
  return p;
}

void ExpectId(const Packet& p, CommandId id) {
  if (p.id != static_cast<uint8_t>(id))
    throw std::invalid_argument("expected an answer to " + CommandName(static_cast<uint8_t>(id)) + ", got " +
                                CommandName(p.id));
}

}  // namespace

std::string CommandName(uint8_t id) {
  switch (static_cast<CommandId>(id)) {
    case CommandId::kGetPose:
      return "GetPose (10)";
    case CommandId::kGetAlarmsState:
      return "GetAlarmsState (20)";
    case CommandId::kClearAllAlarmsState:
      return "ClearAllAlarmsState (21)";
    case CommandId::kSetHomeCmd:
      return "SetHOMECmd (31)";
    case CommandId::kSetEndEffectorSuctionCup:
      return "SetEndEffectorSuctionCup (62)";
    case CommandId::kSetEndEffectorGripper:
      return "SetEndEffectorGripper (63)";
    case CommandId::kSetPtpJointParams:
      return "SetPTPJointParams (80)";
    case CommandId::kSetPtpCommonParams:
      return "SetPTPCommonParams (83)";
    case CommandId::kSetPtpCmd:
      return "SetPTPCmd (84)";
    case CommandId::kSetWaitCmd:
      return "SetWAITCmd (110)";
    case CommandId::kSetQueuedCmdStartExec:
      return "SetQueuedCmdStartExec (240)";
    case CommandId::kSetQueuedCmdStopExec:
      return "SetQueuedCmdStopExec (241)";
    case CommandId::kSetQueuedCmdForceStopExec:
      return "SetQueuedCmdForceStopExec (242)";
    case CommandId::kSetQueuedCmdClear:
      return "SetQueuedCmdClear (245)";
    case CommandId::kGetQueuedCmdCurrentIndex:
      return "GetQueuedCmdCurrentIndex (246)";
  }
  return "command " + std::to_string(id);
}

uint8_t Checksum(const Bytes& payload) {
  unsigned sum = 0;
  for (uint8_t b : payload) sum += b;
  return static_cast<uint8_t>((256 - sum % 256) % 256);
}

Bytes Encode(const Packet& p) {
  if (p.params.size() > kMaxParams)
    throw std::invalid_argument(CommandName(p.id) + ": " + std::to_string(p.params.size()) +
                                " parameter bytes, at most 253 fit a packet");
  Bytes out;
  out.reserve(p.params.size() + 6);
  out.push_back(kHeader);
  out.push_back(kHeader);
  out.push_back(static_cast<uint8_t>(p.params.size() + 2));
  out.push_back(p.id);
  out.push_back(p.ctrl());
  for (uint8_t b : p.params) out.push_back(b);
  out.push_back(Checksum(Bytes(out.begin() + 3, out.end())));
  return out;
}

std::string Hex(const Bytes& b) {
  std::string s;
  char buf[4];
  for (size_t i = 0; i < b.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%02X", b[i]);
    if (i) s += ' ';
    s += buf;
  }
  return s;
}

Decoder::Result Decoder::Feed(const uint8_t* data, size_t n) {
  Result r;
  buf_.insert(buf_.end(), data, data + n);
  size_t at = 0, skipped = 0;
  auto flush_skipped = [&]() {
    if (skipped) r.errors.push_back("skipped " + std::to_string(skipped) + " byte(s) before a packet header");
    skipped = 0;
  };
  while (true) {
    // Find a header.
    while (at + 1 < buf_.size() && !(buf_[at] == kHeader && buf_[at + 1] == kHeader)) ++at, ++skipped;
    if (at + 1 >= buf_.size()) {
      // Keep a lone trailing 0xAA: it may start the next header.
      if (at < buf_.size() && buf_[at] != kHeader) ++at, ++skipped;
      break;
    }
    if (at + 3 > buf_.size()) break;  // header seen, length not yet
    const size_t len = buf_[at + 2];
    if (len == kHeader) {
      // AA AA AA: no command of the protocol is 170 bytes long, so the header starts one byte later (a stray 0xAA
      // before a real packet would otherwise make the decoder wait for 170 bytes that never come).
      ++at, ++skipped;
      continue;
    }
    if (len < 2) {
      flush_skipped();
      r.errors.push_back("impossible length " + std::to_string(len) + " after a header; resynchronising");
      at += 1, skipped = 0;  // the second 0xAA may start a real header
      continue;
    }
    if (at + 3 + len + 1 > buf_.size()) break;  // incomplete: wait for more bytes
    const Bytes payload(buf_.begin() + at + 3, buf_.begin() + at + 3 + len);
    const uint8_t got = buf_[at + 3 + len], want = Checksum(payload);
    if (got != want) {
      flush_skipped();
      char m[96];
      std::snprintf(m, sizeof m, "bad checksum (got 0x%02X, expected 0x%02X) in a packet of length %zu", got, want,
                    len);
      r.errors.push_back(m);
      at += 1;  // resynchronise from the next byte: a real header may sit inside the broken one
      continue;
    }
    flush_skipped();
    Packet p;
    p.id = payload[0];
    p.write = payload[1] & 1;
    p.queued = payload[1] & 2;
    p.params.assign(payload.begin() + 2, payload.end());
    r.packets.push_back(std::move(p));
    at += 3 + len + 1;
  }
  flush_skipped();
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<long>(std::min(at, buf_.size())));
  // An incomplete packet never grows beyond the longest possible one.
  if (buf_.size() > 3 + 255 + 1) {
    r.errors.push_back("dropped " + std::to_string(buf_.size()) + " bytes without a complete packet");
    buf_.clear();
  }
  return r;
}

Packet DecodeOne(const Bytes& b) {
  if (b.size() < 6)
    throw std::invalid_argument("packet too short (" + std::to_string(b.size()) + " bytes: " + Hex(b) + ")");
  if (b[0] != kHeader || b[1] != kHeader) throw std::invalid_argument("packet does not start with AA AA: " + Hex(b));
  const size_t len = b[2];
  if (len < 2) throw std::invalid_argument("packet length " + std::to_string(len) + " is below 2: " + Hex(b));
  if (b.size() < 3 + len + 1)
    throw std::invalid_argument("truncated packet: length " + std::to_string(len) + " needs " +
                                std::to_string(4 + len) + " bytes, got " + std::to_string(b.size()) + ": " + Hex(b));
  if (b.size() > 3 + len + 1)
    throw std::invalid_argument(std::to_string(b.size() - 4 - len) + " byte(s) after the packet: " + Hex(b));
  // The checksum of these bytes themselves: a streaming decoder would resynchronise inside a broken packet and could
  // return a valid one that ends where it ends (found by fuzzing: tests/fuzz_regressions/dobot_decode/).
  const Bytes payload(b.begin() + 3, b.begin() + 3 + static_cast<long>(len));
  const uint8_t want = Checksum(payload);
  if (b[3 + len] != want) {
    char m[64];
    std::snprintf(m, sizeof m, "bad checksum (got 0x%02X, expected 0x%02X) in ", b[3 + len], want);
    throw std::invalid_argument(m + Hex(b));
  }
  Packet p;
  p.id = payload[0];
  p.write = payload[1] & 1;
  p.queued = payload[1] & 2;
  p.params.assign(payload.begin() + 2, payload.end());
  return p;
}

ParamWriter& ParamWriter::U8(uint8_t v) {
  b_.push_back(v);
  return *this;
}
ParamWriter& ParamWriter::U32(uint32_t v) {
  for (int i = 0; i < 4; ++i) b_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  return *this;
}
ParamWriter& ParamWriter::U64(uint64_t v) {
  for (int i = 0; i < 8; ++i) b_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  return *this;
}
ParamWriter& ParamWriter::F32(float v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  return U32(u);
}

void ParamReader::Need(size_t n) const {
  if (at_ + n > b_.size())
    throw std::invalid_argument(what_ + ": " + std::to_string(b_.size()) + " parameter bytes, expected at least " +
                                std::to_string(at_ + n));
}
uint8_t ParamReader::U8() {
  Need(1);
  return b_[at_++];
}
uint32_t ParamReader::U32() {
  Need(4);
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(b_[at_ + i]) << (8 * i);
  at_ += 4;
  return v;
}
uint64_t ParamReader::U64() {
  Need(8);
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(b_[at_ + i]) << (8 * i);
  at_ += 8;
  return v;
}
float ParamReader::F32() {
  const uint32_t u = U32();
  float v;
  std::memcpy(&v, &u, 4);
  return v;
}
void ParamReader::End() const {
  if (at_ != b_.size())
    throw std::invalid_argument(what_ + ": " + std::to_string(b_.size()) + " parameter bytes, expected " +
                                std::to_string(at_));
}

Packet GetPoseRequest() { return Make(CommandId::kGetPose, false, false); }
Packet GetAlarmsStateRequest() { return Make(CommandId::kGetAlarmsState, false, false); }
Packet ClearAllAlarmsStateRequest() { return Make(CommandId::kClearAllAlarmsState, true, false); }
Packet SetHomeCmdRequest(bool queued) {
  return Make(CommandId::kSetHomeCmd, true, queued, ParamWriter().U32(0).bytes());  // uint32 reserved
}
Packet SetEndEffectorSuctionCupRequest(bool enable, bool suck, bool queued) {
  return Make(CommandId::kSetEndEffectorSuctionCup, true, queued, ParamWriter().U8(enable).U8(suck).bytes());
}
Packet SetEndEffectorGripperRequest(bool enable, bool grip, bool queued) {
  return Make(CommandId::kSetEndEffectorGripper, true, queued, ParamWriter().U8(enable).U8(grip).bytes());
}
Packet SetPtpJointParamsRequest(const PtpJointParams& p, bool queued) {
  ParamWriter w;
  for (float v : p.velocity) w.F32(v);
  for (float a : p.acceleration) w.F32(a);
  return Make(CommandId::kSetPtpJointParams, true, queued, w.bytes());
}
Packet SetPtpCommonParamsRequest(const PtpCommonParams& p, bool queued) {
  return Make(CommandId::kSetPtpCommonParams, true, queued,
              ParamWriter().F32(p.velocity_ratio).F32(p.acceleration_ratio).bytes());
}
Packet SetPtpCmdRequest(const PtpCmd& c, bool queued) {
  return Make(CommandId::kSetPtpCmd, true, queued,
              ParamWriter().U8(static_cast<uint8_t>(c.mode)).F32(c.x).F32(c.y).F32(c.z).F32(c.r).bytes());
}
Packet SetWaitCmdRequest(uint32_t ms, bool queued) {
  return Make(CommandId::kSetWaitCmd, true, queued, ParamWriter().U32(ms).bytes());
}
Packet SetQueuedCmdStartExecRequest() { return Make(CommandId::kSetQueuedCmdStartExec, true, false); }
Packet SetQueuedCmdStopExecRequest() { return Make(CommandId::kSetQueuedCmdStopExec, true, false); }
Packet SetQueuedCmdForceStopExecRequest() { return Make(CommandId::kSetQueuedCmdForceStopExec, true, false); }
Packet SetQueuedCmdClearRequest() { return Make(CommandId::kSetQueuedCmdClear, true, false); }
Packet GetQueuedCmdCurrentIndexRequest() { return Make(CommandId::kGetQueuedCmdCurrentIndex, false, false); }

Pose ParsePose(const Packet& a) {
  ExpectId(a, CommandId::kGetPose);
  ParamReader r(a.params, "GetPose answer");
  Pose p;
  p.x = r.F32(), p.y = r.F32(), p.z = r.F32(), p.r = r.F32();
  for (float& j : p.joints) j = r.F32();
  r.End();
  return p;
}

Alarms ParseAlarms(const Packet& a) {
  ExpectId(a, CommandId::kGetAlarmsState);
  ParamReader r(a.params, "GetAlarmsState answer");
  Alarms al{};
  for (uint8_t& b : al) b = r.U8();
  r.End();
  return al;
}

uint64_t ParseQueuedIndex(const Packet& a) {
  ParamReader r(a.params, CommandName(a.id) + " answer (queue index)");
  const uint64_t v = r.U64();
  r.End();
  return v;
}

std::vector<int> ActiveAlarms(const Alarms& a) {
  std::vector<int> on;
  for (int i = 0; i < 128; ++i)
    if (a[i / 8] >> (i % 8) & 1) on.push_back(i);
  return on;
}

PtpCmd ParsePtpCmd(const Packet& q) {
  ExpectId(q, CommandId::kSetPtpCmd);
  ParamReader r(q.params, "SetPTPCmd");
  PtpCmd c;
  const uint8_t mode = r.U8();
  if (mode > 9) throw std::invalid_argument("SetPTPCmd: mode " + std::to_string(mode) + " is not a PTP mode (0-9)");
  c.mode = static_cast<PtpMode>(mode);
  c.x = r.F32(), c.y = r.F32(), c.z = r.F32(), c.r = r.F32();
  r.End();
  return c;
}

PtpJointParams ParsePtpJointParams(const Packet& q) {
  ExpectId(q, CommandId::kSetPtpJointParams);
  ParamReader r(q.params, "SetPTPJointParams");
  PtpJointParams p;
  for (float& v : p.velocity) v = r.F32();
  for (float& v : p.acceleration) v = r.F32();
  r.End();
  return p;
}

PtpCommonParams ParsePtpCommonParams(const Packet& q) {
  ExpectId(q, CommandId::kSetPtpCommonParams);
  ParamReader r(q.params, "SetPTPCommonParams");
  PtpCommonParams p;
  p.velocity_ratio = r.F32(), p.acceleration_ratio = r.F32();
  r.End();
  return p;
}

uint32_t ParseWaitMs(const Packet& q) {
  ExpectId(q, CommandId::kSetWaitCmd);
  ParamReader r(q.params, "SetWAITCmd");
  const uint32_t v = r.U32();
  r.End();
  return v;
}

std::pair<bool, bool> ParseEndEffector(const Packet& q) {
  ParamReader r(q.params, CommandName(q.id));
  const bool enable = r.U8() != 0, on = r.U8() != 0;
  r.End();
  return {enable, on};
}

Packet PoseAnswer(const Pose& p) {
  ParamWriter w;
  w.F32(p.x).F32(p.y).F32(p.z).F32(p.r);
  for (float j : p.joints) w.F32(j);
  return Make(CommandId::kGetPose, false, false, w.bytes());
}

Packet AlarmsAnswer(const Alarms& a) {
  return Make(CommandId::kGetAlarmsState, false, false, Bytes(a.begin(), a.end()));
}

Packet IndexAnswer(const Packet& q, uint64_t index) {
  Packet p = q;
  p.params = ParamWriter().U64(index).bytes();
  return p;
}

Packet EmptyAnswer(const Packet& q) {
  Packet p = q;
  p.params.clear();
  return p;
}

}  // namespace grasp::arm
