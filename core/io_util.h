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

// A recoverable problem found while reading input: the offending item was skipped and counted.
struct Warning {
  std::string file;
  int line = 0;  // 1-based; 0 when the problem is not tied to a line
  std::string message;
  std::string ToString() const;
};

// Reads a whole text file; throws InputError naming the path when it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

// Writes `contents` to `path` atomically: a temporary file in the same folder, flushed, then renamed over the
// target, so a failure never leaves a half-written result. Creates missing parent folders.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents);


}  // namespace grasp
