// Small I/O helpers shared by every stage: errors that name their source, atomic writes.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace grasp {

// Thrown for bad input. The message always names the file (and line or parameter where known).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input of one kind: the data does not determine what was asked (a hand-eye recording whose motions leave a
// direction of the transform unobservable). The message names the input and the directions; commands treat it as
// any InputError (exit 2), the Python module raises its own class for it.
class NotObservableError : public InputError {
 public:
  using InputError::InputError;
};

// A recoverable problem found while reading input: the offending item was skipped and counted.
struct Warning {
  std::string file;
  int line = 0;  // 1-based; 0 when the problem is not tied to a line
  std::string message;
  std::string ToString() const;
};

// Reads a whole text file; throws InputError naming the path when it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

// Thrown when an output cannot be written: a full disk, a read-only file system, no permission, a folder that cannot
// be created. The message is "PATH: what failed: the system's reason" ("No space left on device", "Read-only file
// system", "Permission denied"), PATH being the output the command was asked to write. The command exits 1 (bad
// input, InputError, exits 2).
class OutputError : public std::runtime_error {
 public:
  // `err` is an errno value (0: none), its text appended after `what`.
  OutputError(const std::filesystem::path& path, const std::string& what, int err = 0);
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Writes `contents` to `path` atomically: a temporary file in the same folder, flushed to the disk (fsync), then
// renamed over the target, so the target is always either the old file or the complete new one, whatever happens
// (a full disk, a kill, another run writing the same file). Creates missing parent folders. Throws OutputError,
// leaving the old file and no temporary behind.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents);

// The same for an output produced piece by piece (a libtorch archive): Write() as often as needed, then Commit().
// The temporary file is unnamed where the system allows it (Linux O_TMPFILE), so a process killed while writing leaves
// nothing; elsewhere it is ".NAME.tmpPID_RANDOM" beside the target, removed on every failure but a kill. Destroyed
// without Commit(), nothing is written. Every failure throws OutputError naming `path`.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::filesystem::path& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void Write(const void* data, size_t size);
  void Commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  void Discard() noexcept;
  std::filesystem::path path_, named_tmp_;  // named_tmp_ empty while the temporary is unnamed
  int fd_ = -1;
  bool kill_here_ = false;  // the test hook GRASP_TEST_KILL_WRITING (io_util.cc)
};

// Creates `dir` and its missing parents; throws OutputError naming `dir` when that fails.
void CreateOutputFolder(const std::filesystem::path& dir);

// This process's peak resident memory (VmHWM in /proc/self/status), in kB; 0 where it cannot be read.
long PeakResidentKb();

// This program's own file (/proc/self/exe); empty where it cannot be read.
std::filesystem::path ThisExecutable();

// Keeps freed memory in the heap instead of giving it back to the system at once (glibc's mmap and trim thresholds
// raised to 256 and 512 MB): libtorch allocates and frees tensors of a few MB at every layer, and glibc would map and
// unmap each one, a page fault per page. Measured: a training epoch's wall time halved in the command; in a Python
// process detection on Cornell's frames ran 1.0x or 1.7x the command's time from one process to the next without
// it, 1.0x with it. Called by the command at start-up and by the Python module at import (unless the process set
// MALLOC_MMAP_THRESHOLD_ itself).
void KeepFreedMemoryInTheHeap();

}  // namespace grasp
