// An internal header of dobot_client.cc, not meant for users (they log through CommandLog, dobot_client.h): the
// command log's lines, each one JSON object and its newline, made in dobot_client_io.cc.
#pragma once

#include <string>

namespace grasp::arm {

// {"t": t, "dir": dir, "cmd": cmd, "hex": hex} and "\n": a packet sent ("tx") or received ("rx").
std::string CommandLogPacketLine(double t, const char* dir, const std::string& cmd, const std::string& hex);
// {"t": t, "dir": dir, "text": text} and "\n": an error or a note.
std::string CommandLogTextLine(double t, const char* dir, const std::string& text);

}  // namespace grasp::arm
