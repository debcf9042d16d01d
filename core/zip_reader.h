// A reader of zip archives as libtorch writes them (its model files and training checkpoints): the directory, each
// entry's bytes (stored or deflated) and their CRC-32s. It trusts nothing in the file: every entry must lie inside
// the file without overlapping another, only the stored and deflate methods are read, zip64 is refused, and a
// deflated entry inflates only to the size its directory records (callers bound that size before asking for it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace grasp {

struct ZipEntry {
  std::string name;  // without the archive's top folder ("archive/" or the file's stem)
  uint32_t method = 0, crc = 0, size = 0, stored_size = 0;
  size_t data = 0;  // offset of the entry's (stored or deflated) bytes in the archive
};

// The entries of the archive `bytes`. Throws InputError "WHERE: not a readable WHAT (why; corrupted or truncated?)"
// on anything outside the rules above; `what` names the kind of file ("model archive", "checkpoint").
std::vector<ZipEntry> ZipEntries(const std::string& bytes, const std::string& where, const std::string& what);

// The entry's bytes, inflated when deflated; throws the same InputError when they do not inflate to e.size.
std::string ZipEntryBytes(const std::string& bytes, const ZipEntry& e, const std::string& where,
                          const std::string& what);

// Whether `size` bytes at `data` have the entry's CRC-32.
bool ZipCrcMatches(const char* data, size_t size, const ZipEntry& e);
inline bool ZipCrcMatches(const std::string& data, const ZipEntry& e) {
  return ZipCrcMatches(data.data(), data.size(), e);
}

// The unsigned little-endian integer of `bytes` (1 to 4) bytes at `at` of `b` (as zip directories and libtorch's
// pickles store them); the caller bounds `at + bytes` by b.size().
uint32_t LittleEndian(const std::string& b, size_t at, int bytes);

// The entry called `name`, or nullptr.
const ZipEntry* FindZipEntry(const std::vector<ZipEntry>& entries, const std::string& name);

// Throws the InputError of this file's readers: "WHERE: not a readable WHAT (WHY; corrupted or truncated?)".
[[noreturn]] void NotAReadableArchive(const std::string& where, const std::string& what, const std::string& why);

}  // namespace grasp
