// The command log's lines (dobot_client_io.h): one JSON object each, as docs/formats.md describes them.
#include <grasp/arm/dobot_client_io.h>

#include <nlohmann/json.hpp>

namespace grasp::arm {

std::string CommandLogPacketLine(double t, const char* dir, const std::string& cmd, const std::string& hex) {
  return nlohmann::json{{"t", t}, {"dir", dir}, {"cmd", cmd}, {"hex", hex}}.dump() + "\n";
}

std::string CommandLogTextLine(double t, const char* dir, const std::string& text) {
  return nlohmann::json{{"t", t}, {"dir", dir}, {"text", text}}.dump() + "\n";
}

}  // namespace grasp::arm
