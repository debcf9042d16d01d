#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <malloc.h>
#include <fstream>
#include <random>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

namespace grasp {

std::string Warning::ToString() const {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ":" << line;
  os << ": " << message;
  return os.str();
}

std::string ReadTextFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": read error");
  return ss.str();
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path) {
  return ParseJsonText(ReadTextFile(path), path.string());
}

OutputError::OutputError(const std::filesystem::path& path, const std::string& what, int err)
    : std::runtime_error(path.string() + ": " + what + (err ? ": " + std::string(std::strerror(err)) : "")),
      path_(path) {}

void CreateOutputFolder(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw OutputError(dir, "cannot create the folder: " + ec.message());
}

namespace {

// A test hook, read once: GRASP_TEST_KILL_WRITING=NAME makes the process kill itself (SIGKILL) in the middle of
// writing the output named NAME (half of its first piece written), so tests can check what such a kill leaves.
const char* KillWritingName() {
  static const char* name = [] {
    const char* v = std::getenv("GRASP_TEST_KILL_WRITING");
    return v && *v ? v : nullptr;
  }();
  return name;
}

bool ProcFdUsable() {
  static const bool ok = ::access("/proc/self/fd", X_OK) == 0;
  return ok;
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(const std::filesystem::path& path) : path_(path) {
  namespace fs = std::filesystem;
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw OutputError(path, "cannot create its folder " + parent.string() + ": " + ec.message());
  if (const char* k = KillWritingName()) kill_here_ = path.filename() == k;
#ifdef O_TMPFILE
  // An unnamed file in the target's folder (same file system, so it can be renamed into place): a kill while writing
  // leaves nothing. It is given a name only once complete (Commit). File systems without O_TMPFILE say so with one
  // of these errors; a read-only or forbidden folder with its own, which is the answer.
  if (ProcFdUsable()) {
    fd_ = ::open(parent.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
    if (fd_ >= 0) return;
    if (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL && errno != ENOENT)
      throw OutputError(path, "cannot write in " + parent.string(), errno);
  }
#endif
  std::random_device rd;
  for (int attempt = 0; fd_ < 0; ++attempt) {
    named_tmp_ =
        parent / ("." + path.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
    fd_ = ::open(named_tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && (errno != EEXIST || attempt > 8)) {
      const int err = errno;
      named_tmp_.clear();
      throw OutputError(path, "cannot write in " + parent.string(), err);
    }
  }
}

AtomicFileWriter::~AtomicFileWriter() { Discard(); }

void AtomicFileWriter::Discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!named_tmp_.empty()) ::unlink(named_tmp_.c_str());
  named_tmp_.clear();
}

void AtomicFileWriter::Write(const void* data, size_t size) {
  if (fd_ < 0) throw OutputError(path_, "written after it was committed or failed");
  const char* p = static_cast<const char*>(data);
  if (kill_here_) {
    const size_t half = size / 2;
    for (size_t done = 0; done < half;) {
      const ssize_t n = ::write(fd_, p + done, half - done);
      if (n <= 0) break;
      done += n;
    }
    std::raise(SIGKILL);
  }
  for (size_t done = 0; done < size;) {
    const ssize_t n = ::write(fd_, p + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      Discard();
      throw OutputError(path_, "cannot write", err);
    }
    done += n;
  }
}

void AtomicFileWriter::Commit() {
  if (fd_ < 0) throw OutputError(path_, "committed twice or after a failure");
  if (::fsync(fd_) != 0) {
    const int err = errno;
    Discard();
    throw OutputError(path_, "cannot write (flushing to the disk)", err);
  }
  if (named_tmp_.empty()) {
    // Name the unnamed file beside the target, then rename it over the target: rename is what replaces a file
    // atomically (linkat refuses an existing name).
    const std::filesystem::path parent = path_.has_parent_path() ? path_.parent_path() : std::filesystem::path(".");
    std::random_device rd;
    const std::string proc = "/proc/self/fd/" + std::to_string(fd_);
    for (int attempt = 0; named_tmp_.empty(); ++attempt) {
      const std::filesystem::path t =
          parent / ("." + path_.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
      if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, t.c_str(), AT_SYMLINK_FOLLOW) == 0) {
        named_tmp_ = t;
      } else if (errno != EEXIST || attempt > 8) {
        const int err = errno;
        Discard();
        throw OutputError(path_, "cannot write in " + parent.string(), err);
      }
    }
  }
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) {
    const int err = errno;
    Discard();
    throw OutputError(path_, "cannot write (closing)", err);
  }
  if (::rename(named_tmp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    Discard();
    throw OutputError(path_, "cannot replace it with the new file", err);
  }
  named_tmp_.clear();
}

void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents) {
  AtomicFileWriter w(path);
  w.Write(contents.data(), contents.size());
  w.Commit();
}

long PeakResidentKb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream v(line.substr(6));
      long kb = 0;
      v >> kb;
      return kb;
    }
  return 0;
}

void KeepFreedMemoryInTheHeap() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
}

std::filesystem::path ThisExecutable() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : p;
}

}  // namespace grasp
