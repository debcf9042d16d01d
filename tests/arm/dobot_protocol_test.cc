// The Dobot Magician protocol codec against byte strings worked by hand from the protocol's rules
// (Dobot Magician Communication Protocol V1.1.5, section 2.1 "packet": 0xAA 0xAA, len = 2 + params, id, ctrl with
// bit 0 rw and bit 1 isQueued, params little-endian, checksum = two's complement of the byte sum of id, ctrl and
// params; the command table of section 3 for each id's rw/isQueued and parameters). Each expected string's
// checksum is worked in the comment beside it. GetPose's request, AA AA 02 0A 00 F6, is the protocol document's
// own example.
#include <random>

#include <gtest/gtest.h>

#include <grasp/arm/dobot_protocol.h>

namespace grasp::arm {
namespace {

Bytes H(const std::string& hex) {
  Bytes b;
  for (size_t i = 0; i < hex.size();) {
    if (hex[i] == ' ') {
      ++i;
      continue;
    }
    b.push_back(static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
    i += 2;
  }
  return b;
}

void ExpectRoundTrip(const Packet& p, const std::string& hex) {
  EXPECT_EQ(Hex(Encode(p)), hex) << CommandName(p.id);
  EXPECT_TRUE(DecodeOne(H(hex)) == p) << CommandName(p.id);
}

TEST(DobotProtocol, RequestsWorkedByHand) {
  ExpectRoundTrip(GetPoseRequest(), "AA AA 02 0A 00 F6");                     // 0x0A -> 256 - 10 = 246
  ExpectRoundTrip(GetAlarmsStateRequest(), "AA AA 02 14 00 EC");              // 20 -> 236
  ExpectRoundTrip(ClearAllAlarmsStateRequest(), "AA AA 02 15 01 EA");         // 21 + 1 = 22 -> 234
  ExpectRoundTrip(SetHomeCmdRequest(true), "AA AA 06 1F 03 00 00 00 00 DE");  // 31 + 3 = 34 -> 222
  ExpectRoundTrip(SetEndEffectorSuctionCupRequest(true, true, true), "AA AA 04 3E 03 01 01 BD");  // 62+3+2 = 67
  ExpectRoundTrip(SetEndEffectorGripperRequest(true, false, true), "AA AA 04 3F 03 01 00 BD");    // 63+3+1 = 67
  // 200.0f = 0x43480000 -> 00 00 48 43; sum 80 + 1 + 8 * (0x48 + 0x43) = 1193 = 169 mod 256 -> 87 = 0x57.
  ExpectRoundTrip(SetPtpJointParamsRequest(PtpJointParams{}, false),
                  "AA AA 22 50 01 00 00 48 43 00 00 48 43 00 00 48 43 00 00 48 43 00 00 48 43 00 00 48 43 00 00 48 "
                  "43 00 00 48 43 57");
  // 100.0f = 0x42C80000; sum 83 + 1 + 2 * (0xC8 + 0x42) = 616 = 104 mod 256 -> 152 = 0x98.
  ExpectRoundTrip(SetPtpCommonParamsRequest({100, 100}, false), "AA AA 0A 53 01 00 00 C8 42 00 00 C8 42 98");
  // MOVJ_XYZ (mode 1) to (200, 0, 50) r 0: 50.0f = 0x42480000; sum 84 + 3 + 1 + 139 + 138 = 365 = 109 -> 147.
  PtpCmd c;
  c.mode = PtpMode::kMovjXyz, c.x = 200, c.y = 0, c.z = 50, c.r = 0;
  ExpectRoundTrip(SetPtpCmdRequest(c, true), "AA AA 13 54 03 01 00 00 48 43 00 00 00 00 00 00 48 42 00 00 00 00 93");
  c.mode = PtpMode::kMovlXyz;  // mode 2: one more -> 146 = 0x92
  ExpectRoundTrip(SetPtpCmdRequest(c, true), "AA AA 13 54 03 02 00 00 48 43 00 00 00 00 00 00 48 42 00 00 00 00 92");
  // MOVJ_ANGLE (mode 4) to joints 10, 20, 30, 40 deg: 0x41200000, 0x41A00000, 0x41F00000, 0x42200000;
  // sum 84 + 3 + 4 + 97 + 225 + 305 + 98 = 816 = 48 mod 256 -> 208 = 0xD0.
  PtpCmd a;
  a.mode = PtpMode::kMovjAngle, a.x = 10, a.y = 20, a.z = 30, a.r = 40;
  ExpectRoundTrip(SetPtpCmdRequest(a, true), "AA AA 13 54 03 04 00 00 20 41 00 00 A0 41 00 00 F0 41 00 00 20 42 D0");
  // SetWAITCmd 1000 ms = 0x3E8: sum 110 + 3 + 0xE8 + 0x03 = 348 = 92 -> 164 = 0xA4.
  ExpectRoundTrip(SetWaitCmdRequest(1000, true), "AA AA 06 6E 03 E8 03 00 00 A4");
  ExpectRoundTrip(SetQueuedCmdStartExecRequest(), "AA AA 02 F0 01 0F");      // 241 -> 15
  ExpectRoundTrip(SetQueuedCmdStopExecRequest(), "AA AA 02 F1 01 0E");       // 242 -> 14
  ExpectRoundTrip(SetQueuedCmdForceStopExecRequest(), "AA AA 02 F2 01 0D");  // 243 -> 13
  ExpectRoundTrip(SetQueuedCmdClearRequest(), "AA AA 02 F5 01 0A");          // 246 -> 10
  ExpectRoundTrip(GetQueuedCmdCurrentIndexRequest(), "AA AA 02 F6 00 0A");   // 246 -> 10
}

TEST(DobotProtocol, AnswersWorkedByHand) {
  // GetPose's answer: x 200, y 0, z 50, r 0, joints 0: sum 10 + 139 + 138 = 287 = 31 -> 225 = 0xE1.
  const Packet pose =
      DecodeOne(H("AA AA 22 0A 00 00 00 48 43 00 00 00 00 00 00 48 42 00 00 00 00 00 00 00 00 00 00 00 "
                  "00 00 00 00 00 00 00 00 00 E1"));
  const Pose p = ParsePose(pose);
  EXPECT_EQ(p.x, 200.f);
  EXPECT_EQ(p.y, 0.f);
  EXPECT_EQ(p.z, 50.f);
  EXPECT_EQ(p.joints[3], 0.f);
  Pose q;
  q.x = 200, q.z = 50;
  EXPECT_EQ(Hex(Encode(PoseAnswer(q))), Hex(Encode(pose)));
  // A queued SetPTPCmd's answer with queue index 5: sum 84 + 3 + 5 = 92 -> 164 = 0xA4.
  const Packet idx = DecodeOne(H("AA AA 0A 54 03 05 00 00 00 00 00 00 00 A4"));
  EXPECT_EQ(ParseQueuedIndex(idx), 5u);
  // GetQueuedCmdCurrentIndex's answer, index 0x0102 = 258: sum 246 + 2 + 1 = 249 -> 7.
  EXPECT_EQ(ParseQueuedIndex(DecodeOne(H("AA AA 0A F6 00 02 01 00 00 00 00 00 00 07"))), 258u);
  // GetAlarmsState's answer, alarm bits 0x11 (byte 2, bit 1) and 0x50 (byte 10, bit 0): sum 20 + 2 + 1 = 23 -> 233.
  const Alarms al = ParseAlarms(DecodeOne(H("AA AA 12 14 00 00 00 02 00 00 00 00 00 00 00 01 00 00 00 00 00 E9")));
  EXPECT_EQ(ActiveAlarms(al), (std::vector<int>{0x11, 0x50}));
  // Wrong sizes are errors that say so.
  EXPECT_THROW(ParsePose(DecodeOne(H("AA AA 03 0A 00 01 F5"))), std::invalid_argument);
  EXPECT_THROW(ParseQueuedIndex(DecodeOne(H("AA AA 03 54 03 05 A4"))), std::invalid_argument);
}

TEST(DobotProtocol, BadChecksumAndTruncationAreRejected) {
  try {
    DecodeOne(H("AA AA 02 0A 00 F5"));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  try {
    DecodeOne(H("AA AA 06 1F 03 00 00"));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  EXPECT_THROW(DecodeOne(H("AB AA 02 0A 00 F6")), std::invalid_argument);
  EXPECT_THROW(DecodeOne(H("AA AA 01 0A F6 00")), std::invalid_argument);
  EXPECT_THROW(DecodeOne(H("AA AA 02 0A 00 F6 00")), std::invalid_argument);
  // The streaming decoder reports the bad checksum and keeps the good packet that follows.
  Decoder d;
  const Decoder::Result r = d.Feed(H("AA AA 02 0A 00 F5 AA AA 02 14 00 EC"));
  ASSERT_EQ(r.packets.size(), 1u);
  EXPECT_EQ(r.packets[0].id, 20);
  ASSERT_FALSE(r.errors.empty());
  EXPECT_NE(r.errors[0].find("bad checksum"), std::string::npos);
}

TEST(DobotProtocol, StreamingDecoderAcrossSplitsAndGarbage) {
  const Bytes a = Encode(GetPoseRequest()), b = Encode(SetWaitCmdRequest(1000, true));
  Bytes stream = {0x00, 0x13, 0xAA};  // garbage, then a lone 0xAA that is no header
  stream.insert(stream.end(), a.begin(), a.end());
  stream.insert(stream.end(), {0xAA, 0x55});
  stream.insert(stream.end(), b.begin(), b.end());
  // Byte by byte: the same two packets.
  Decoder d;
  std::vector<Packet> got;
  for (uint8_t x : stream) {
    const Decoder::Result r = d.Feed(&x, 1);
    got.insert(got.end(), r.packets.begin(), r.packets.end());
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(got[0] == GetPoseRequest());
  EXPECT_TRUE(got[1] == SetWaitCmdRequest(1000, true));
  EXPECT_EQ(d.pending(), 0u);
}

// Random bytes never crash the decoder, its buffer stays bounded, and a valid packet after them is found (at the
// latest once the garbage's partial packets are flushed by enough bytes).
TEST(DobotProtocol, RandomBytesNeverCrashAndTheNextPacketIsFound) {
  std::mt19937_64 rng(7);
  const Bytes good = Encode(GetQueuedCmdCurrentIndexRequest());
  for (int trial = 0; trial < 2000; ++trial) {
    Decoder d;
    Bytes junk(rng() % 64);
    for (uint8_t& x : junk) x = static_cast<uint8_t>(rng() % 4 == 0 ? 0xAA : rng());
    d.Feed(junk);
    EXPECT_LE(d.pending(), 259u);
    // After at most one maximal packet's worth of filler, the decoder is back in sync.
    Bytes filler(260, 0x00);
    d.Feed(filler);
    const Decoder::Result r = d.Feed(good);
    ASSERT_EQ(r.packets.size(), 1u) << "trial " << trial;
    EXPECT_TRUE(r.packets[0] == GetQueuedCmdCurrentIndexRequest());
  }
}

TEST(DobotProtocol, TooManyParamsIsAnError) {
  Packet p;
  p.id = 84;
  p.params.assign(254, 0);
  EXPECT_THROW(Encode(p), std::invalid_argument);
}

}  // namespace
}  // namespace grasp::arm
