#include <grasp/core/zip_reader.h>

#include <zlib.h>

#include <algorithm>
#include <new>
#include <utility>

#include <grasp/core/io_util.h>

namespace grasp {

uint32_t LittleEndian(const std::string& b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

void NotAReadableArchive(const std::string& where, const std::string& what, const std::string& why) {
  throw InputError(where + ": not a readable " + what + " (" + why + "; corrupted or truncated?)");
}

std::string ZipEntryBytes(const std::string& b, const ZipEntry& e, const std::string& where, const std::string& what) {
  if (e.method == 0) return b.substr(e.data, e.size);
  std::string out(e.size, '\0');
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) throw std::bad_alloc();
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(b.data() + e.data));
  z.avail_in = e.stored_size;
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = e.size;
  const int rc = inflate(&z, Z_FINISH);
  const bool whole = rc == Z_STREAM_END && z.avail_out == 0;
  inflateEnd(&z);
  if (!whole) NotAReadableArchive(where, what, "entry " + e.name + " does not inflate to its recorded size");
  return out;
}

bool ZipCrcMatches(const char* data, size_t size, const ZipEntry& e) {
  return crc32(0, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(size)) == e.crc;
}

const ZipEntry* FindZipEntry(const std::vector<ZipEntry>& entries, const std::string& name) {
  for (const ZipEntry& e : entries)
    if (e.name == name) return &e;
  return nullptr;
}

std::vector<ZipEntry> ZipEntries(const std::string& b, const std::string& where, const std::string& what) {
  const auto bad = [&](const std::string& why) { NotAReadableArchive(where, what, why); };
  if (b.size() < 22) bad("too short for a zip archive");
  size_t eocd = std::string::npos;
  for (size_t i = b.size() - 22, n = 0; n <= 65535; --i, ++n) {
    if (LittleEndian(b, i, 4) == 0x06054b50) {
      eocd = i;
      break;
    }
    if (i == 0) break;
  }
  if (eocd == std::string::npos) bad("no zip directory");
  const size_t entries = LittleEndian(b, eocd + 10, 2), cd_size = LittleEndian(b, eocd + 12, 4),
               cd_at = LittleEndian(b, eocd + 16, 4);
  if (entries == 0xFFFF || cd_at == 0xFFFFFFFF) bad("a zip64 archive, which grasp train does not write");
  if (cd_at + cd_size > eocd) bad("the zip directory lies outside the file");
  std::vector<ZipEntry> out;
  std::vector<std::pair<size_t, size_t>> spans;  // each entry's local header to the end of its data
  size_t at = cd_at;
  for (size_t k = 0; k < entries; ++k) {
    if (at + 46 > cd_at + cd_size || LittleEndian(b, at, 4) != 0x02014b50) bad("damaged zip directory");
    ZipEntry e;
    e.method = LittleEndian(b, at + 10, 2), e.crc = LittleEndian(b, at + 16, 4),
    e.stored_size = LittleEndian(b, at + 20, 4);
    e.size = LittleEndian(b, at + 24, 4);
    const size_t name_len = LittleEndian(b, at + 28, 2),
                 entry_end = at + 46 + name_len + LittleEndian(b, at + 30, 2) + LittleEndian(b, at + 32, 2);
    const size_t local = LittleEndian(b, at + 42, 4);
    if (entry_end > cd_at + cd_size) bad("damaged zip directory");
    const std::string full = b.substr(at + 46, name_len);
    at = entry_end;
    const size_t slash = full.find('/');
    if (slash == std::string::npos || slash == 0) bad("entry " + full + " lies outside the archive's folder");
    e.name = full.substr(slash + 1);
    if (e.method != 0 && e.method != 8)
      bad("entry " + e.name + " is compressed with method " + std::to_string(e.method));
    if (e.method == 0 && e.stored_size != e.size) bad("entry " + e.name + " is stored with two sizes");
    if (local + 30 > cd_at || LittleEndian(b, local, 4) != 0x04034b50) bad("entry " + e.name + " has no header");
    e.data = local + 30 + LittleEndian(b, local + 26, 2) + LittleEndian(b, local + 28, 2);
    if (e.data + e.stored_size > cd_at) bad("entry " + e.name + " is cut short");
    spans.emplace_back(local, e.data + e.stored_size);
    out.push_back(std::move(e));
  }
  std::sort(spans.begin(), spans.end());
  for (size_t k = 1; k < spans.size(); ++k)
    if (spans[k].first < spans[k - 1].second) bad("two entries overlap");
  return out;
}

}  // namespace grasp
