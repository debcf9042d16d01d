// A serial link through POSIX termios: 115200 baud 8N1, raw, no flow control (the Dobot Magician's USB serial
// port, or the pseudo-terminal of `grasp sim-arm`). Reads wait with poll() and a timeout; nothing here blocks
// forever.
#pragma once

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace grasp::arm {

// Thrown when the link fails: the device cannot be opened or configured, went away, or a write failed. The
// message names the device.
class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SerialPort {
 public:
  // Opens and configures `device` (e.g. /dev/ttyUSB0, /dev/ttyACM0, or the path sim-arm prints). Throws LinkError.
  explicit SerialPort(const std::string& device, int baud = 115200);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  void Write(const std::vector<uint8_t>& bytes);  // all of them, or LinkError
  // Whatever arrives within `timeout` (at least one byte, or none when the time runs out). LinkError when the
  // device is gone.
  std::vector<uint8_t> Read(std::chrono::milliseconds timeout);
  // Throws away bytes already received and not read.
  void Flush();
  const std::string& device() const { return device_; }

 private:
  std::string device_;
  int fd_ = -1;
};

// Puts a file descriptor (a pty's side) into raw 8N1 mode at `baud`. Returns false on failure (errno set).
bool ConfigureRaw(int fd, int baud);

}  // namespace grasp::arm
