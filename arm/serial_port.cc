#include <grasp/arm/serial_port.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

namespace grasp::arm {

namespace {

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
  }
  throw LinkError("baud rate " + std::to_string(baud) + " is not supported (9600 ... 230400)");
}

}  // namespace

bool ConfigureRaw(int fd, int baud) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return false;
  cfmakeraw(&t);
  t.c_cflag &= ~(PARENB | CSTOPB | CSIZE | CRTSCTS);
  t.c_cflag |= CS8 | CLOCAL | CREAD;
  t.c_iflag &= ~(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  const speed_t s = BaudConstant(baud);
  cfsetispeed(&t, s);
  cfsetospeed(&t, s);
  return tcsetattr(fd, TCSANOW, &t) == 0;
}

SerialPort::SerialPort(const std::string& device, int baud) : device_(device) {
  fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw LinkError(device + ": cannot open the serial port (" + std::strerror(errno) + ")");
  if (!isatty(fd_)) {
    ::close(fd_);
    throw LinkError(device + ": not a serial port (not a terminal device)");
  }
  if (!ConfigureRaw(fd_, baud)) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw LinkError(device + ": cannot configure 115200 8N1 (" + why + ")");
  }
  tcflush(fd_, TCIOFLUSH);
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

void SerialPort::Write(const std::vector<uint8_t>& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, 1000) <= 0 && errno != EINTR)
        throw LinkError(device_ + ": write timed out (the device does not take bytes)");
      if (p.revents & (POLLHUP | POLLERR)) throw LinkError(device_ + ": the device went away");
      continue;
    }
    throw LinkError(device_ + ": write failed (" + std::strerror(errno) + ")");
  }
}

std::vector<uint8_t> SerialPort::Read(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r < 0) {
    if (errno == EINTR) return {};
    throw LinkError(device_ + ": poll failed (" + std::strerror(errno) + ")");
  }
  if (r == 0) return {};
  std::vector<uint8_t> buf(512);
  const ssize_t n = ::read(fd_, buf.data(), buf.size());
  if (n > 0) {
    buf.resize(static_cast<size_t>(n));
    return buf;
  }
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return {};
  // Readable with 0 bytes, a hang-up, or EIO (a pty whose other side closed): the device is gone.
  throw LinkError(device_ + ": the device went away (" + (n == 0 ? std::string("end of file") : std::strerror(errno)) +
                  ")");
}

void SerialPort::Flush() { tcflush(fd_, TCIFLUSH); }

}  // namespace grasp::arm
