// Model files and the structural check of libtorch archives (model_file.h).
#include <grasp/detect/net/model_file.h>

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/core/zip_reader.h>
#include <grasp/detect/net/config_io.h>

namespace grasp::net {

namespace {

// The grasp_config string as the archive's pickle (data.pkl, libtorch's pickler, protocol 2) holds it: the key as a
// BINUNICODE ('X', 4-byte little-endian length, UTF-8), a memo op (BINPUT 'q' + 1 byte, LONG_BINPUT 'r' + 4 bytes)
// or none, then the value as a BINUNICODE. Empty when the pickle holds no such key.
std::string GraspConfigFromPickle(const std::string& pkl) {
  static const std::string key = std::string("X\x0c\0\0\0", 5) + "grasp_config";
  for (size_t at = pkl.find(key); at != std::string::npos; at = pkl.find(key, at + 1)) {
    size_t v = at + key.size();
    if (v < pkl.size() && pkl[v] == 'q')
      v += 2;
    else if (v < pkl.size() && pkl[v] == 'r')
      v += 5;
    if (v + 5 > pkl.size() || pkl[v] != 'X') continue;
    const size_t len = LittleEndian(pkl, v + 1, 4);
    if (len > pkl.size() - (v + 5)) continue;
    return pkl.substr(v + 5, len);
  }
  return {};
}

const char* kModel = "model archive";

// The grasp_config of an archive, from its data.pkl (stored, as libtorch writes it; CRC-32 checked).
std::string ArchiveGraspConfig(const std::string& b, const std::vector<ZipEntry>& entries, const std::string& where) {
  const ZipEntry* pkl = FindZipEntry(entries, "data.pkl");
  if (!pkl) NotAReadableArchive(where, kModel, "no data.pkl entry");
  if (pkl->method != 0) NotAReadableArchive(where, kModel, "entry data.pkl is compressed; libtorch stores it");
  const std::string bytes = ZipEntryBytes(b, *pkl, where, kModel);
  if (!ZipCrcMatches(bytes, *pkl))
    NotAReadableArchive(where, kModel, "entry data.pkl is damaged: its CRC-32 does not match");
  const std::string config = GraspConfigFromPickle(bytes);
  if (config.empty())
    throw InputError(where + ": model archive has no grasp_config entry (not written by grasp train)");
  return config;
}

// What a model file holds: the network's parameters and buffers and the grasp_config string. SaveModel writes it,
// and LoadModel compares a file with it.
void FillModelArchive(torch::serialize::OutputArchive& archive, GraspNet& model, const std::string& config) {
  model->save(archive);
  archive.write("grasp_config", c10::IValue(config));
}

bool IsTensorData(const ZipEntry& e) { return e.name.rfind("data/", 0) == 0; }

// The reference for this config, made once per process and config (writing one costs a network's construction and
// libtorch's compressor, ~20 MB of buffers under AddressSanitizer); the last few are kept.
std::shared_ptr<const ArchiveReference> ModelReferenceFor(const std::string& config, const GraspNetConfig& net) {
  static std::mutex mutex;
  static std::vector<std::pair<std::string, std::shared_ptr<const ArchiveReference>>> recent;  // newest last
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (size_t i = 0; i < recent.size(); ++i)
      if (recent[i].first == config) {
        auto hit = recent[i];
        recent.erase(recent.begin() + static_cast<std::ptrdiff_t>(i));
        recent.push_back(hit);
        return hit.second;
      }
  }
  GraspNet model(net);
  torch::serialize::OutputArchive archive;
  FillModelArchive(archive, model, config);
  auto ref = std::make_shared<const ArchiveReference>(MakeArchiveReference(archive));
  std::lock_guard<std::mutex> lock(mutex);
  recent.emplace_back(config, ref);
  if (recent.size() > 4) recent.erase(recent.begin());
  return ref;
}

}  // namespace

ArchiveReference MakeArchiveReference(torch::serialize::OutputArchive& archive, const std::string& free_string) {
  std::string bytes;
  archive.save_to([&](const void* data, size_t size) -> size_t {
    bytes.append(static_cast<const char*>(data), size);
    return size;
  });
  ArchiveReference ref;
  ref.entries = ZipEntries(bytes, "the reference archive", "archive");
  for (const ZipEntry& e : ref.entries)
    if (!IsTensorData(e)) ref.contents[e.name] = ZipEntryBytes(bytes, e, "the reference archive", "archive");
  if (!free_string.empty()) {
    const std::string& pkl = ref.contents.at("data.pkl");
    std::string pattern = "X";
    const uint32_t n = static_cast<uint32_t>(free_string.size());
    for (int i = 0; i < 4; ++i) pattern += static_cast<char>((n >> (8 * i)) & 0xFF);
    pattern += free_string;
    const size_t at = pkl.find(pattern);
    if (at == std::string::npos || pkl.find(pattern, at + 1) != std::string::npos)
      throw std::logic_error("MakeArchiveReference: the free string is not in data.pkl exactly once");
    ref.free_at = at;
    ref.free_size = pattern.size();
  }
  return ref;
}

void CheckArchive(const std::string& b, const std::vector<ZipEntry>& entries, const ArchiveReference& ref,
                  const std::string& where, const std::string& what, const std::string& config_name) {
  const auto other = [&](const std::string& why) {
    throw InputError(where + ": not a " + what + " written by grasp train for the network its " + config_name +
                     " describes (" + why + "; written by another program or another libtorch, or damaged)");
  };
  const bool free = ref.free_size > 0;
  for (const ZipEntry& e : entries)
    if (!FindZipEntry(ref.entries, e.name)) other("entry " + e.name + " is not one grasp train writes");
  for (const ZipEntry& w : ref.entries) {
    const ZipEntry* e = FindZipEntry(entries, w.name);
    if (!e) other("entry " + w.name + " is missing");
    if (IsTensorData(w) && e->size != w.size)
      throw InputError(where + ": parameters do not fit the " + config_name + " (tensor data " + w.name + " holds " +
                       std::to_string(e->size) + " bytes, the " + config_name + "'s network " + std::to_string(w.size) +
                       ")");
    const bool sized_freely = free && w.name == "data.pkl";
    if ((!sized_freely && e->size != w.size) || e->method != w.method) other("entry " + w.name + " differs");
  }
  // Every name is one of the reference's and every one of those is here: more entries means a name twice, and
  // libtorch might read the copy not checked below.
  if (entries.size() != ref.entries.size())
    other(std::to_string(entries.size()) + " entries where grasp train writes " + std::to_string(ref.entries.size()));
  const auto damaged = [&](const ZipEntry& e) {
    NotAReadableArchive(where, what, "entry " + e.name + " is damaged: its CRC-32 does not match");
  };
  for (const ZipEntry& w : ref.entries) {
    const ZipEntry& e = *FindZipEntry(entries, w.name);
    if (free && w.name == "data.pkl") {
      // The pickle as the reference's but for one string's value (BINUNICODE: 'X', 4-byte length, bytes): the same
      // bytes before it and after it. Bounded: the entry lies inside the file (ZipEntries) and is stored.
      if (e.method != 0) other("entry data.pkl differs");
      if (!ZipCrcMatches(b.data() + e.data, e.size, e)) damaged(e);
      const std::string& want = ref.contents.at(w.name);
      const size_t head = ref.free_at, tail = want.size() - ref.free_at - ref.free_size;
      if (e.size < head + 5 + tail || b.compare(e.data, head, want, 0, head) != 0 || b[e.data + head] != 'X')
        other("entry data.pkl differs");
      const size_t len = LittleEndian(b, e.data + head + 1, 4);
      if (len != e.size - head - 5 - tail ||
          b.compare(e.data + e.size - tail, tail, want, want.size() - tail, tail) != 0)
        other("entry data.pkl differs");
      continue;
    }
    if (e.method == 0) {  // checked where it lies, not copied (the tensor data: megabytes)
      if (!ZipCrcMatches(b.data() + e.data, e.size, e)) damaged(e);
      if (!IsTensorData(w) && b.compare(e.data, e.size, ref.contents.at(w.name)) != 0)
        other("entry " + w.name + " differs");
      continue;
    }
    const std::string got = ZipEntryBytes(b, e, where, what);  // its size is the reference's: bounded
    if (!ZipCrcMatches(got, e)) damaged(e);
    if (!IsTensorData(w) && got != ref.contents.at(w.name)) other("entry " + w.name + " differs");
  }
}

void SaveArchiveAtomic(torch::serialize::OutputArchive& archive, const std::filesystem::path& path) {
  AtomicFileWriter out(path);
  // libtorch writes through this function from inside its zip writer, which must not see a failure: an exception
  // would cross its C code, and a short count makes it throw from a destructor (std::terminate, measured with
  // libtorch 1.13). So a failure is kept, the rest of the archive is swallowed, and the failure rethrown after.
  std::optional<OutputError> failed;
  const auto write = [&](const void* data, size_t size) -> size_t {
    if (!failed) {
      try {
        out.Write(data, size);
      } catch (const OutputError& e) {
        failed = e;
      }
    }
    return size;
  };
  try {
    archive.save_to(write);
  } catch (const c10::Error& e) {
    if (failed) throw *failed;
    throw OutputError(path, "cannot write the archive: " + std::string(e.what_without_backtrace()).substr(0, 200));
  }
  if (failed) throw *failed;
  out.Commit();
}

void SaveModel(const std::filesystem::path& path, GraspNet& model, const ModelMeta& meta) {
  torch::serialize::OutputArchive archive;
  FillModelArchive(archive, model, ToJson(meta).dump());
  SaveArchiveAtomic(archive, path);
}

GraspNet LoadModel(const std::filesystem::path& path, ModelMeta* meta) {
  const std::string where = path.string();
  if (!std::filesystem::is_regular_file(path)) throw InputError(where + ": model file not found");
  const std::string bytes = ReadTextFile(path);
  const std::vector<ZipEntry> entries = ZipEntries(bytes, where, kModel);
  const std::string config = ArchiveGraspConfig(bytes, entries, where);
  const std::string config_where = where + ": grasp_config";
  *meta = ModelMetaFromJson(ParseJsonText(config, config_where), config_where);
  CheckArchive(bytes, entries, *ModelReferenceFor(config, meta->net), where, kModel, "grasp_config");
  GraspNet model(meta->net);
  // libtorch reports what it cannot read with c10::Error, or torch::jit::ErrorReport from its pickle reader; both
  // are std::exception. After the checks above neither is expected, but a libtorch error stays an InputError.
  torch::serialize::InputArchive archive;
  try {
    std::istringstream in(bytes);
    archive.load_from(in);
  } catch (const std::exception& e) {
    throw InputError(where + ": not a readable model archive (corrupted or truncated?)");
  }
  c10::IValue v;
  bool found = false;
  try {
    found = archive.try_read("grasp_config", v);
  } catch (const std::exception& e) {
    throw InputError(where + ": grasp_config: unreadable (corrupted archive?)");
  }
  if (!found || !v.isString() || v.toStringRef() != config)
    throw InputError(where + ": model archive has no grasp_config entry (not written by grasp train)");
  // libtorch's load replaces each tensor by the stored one without comparing shapes; compare them here.
  std::map<std::string, std::vector<int64_t>> expected;
  for (const auto& p : model->named_parameters()) expected[p.key()] = p.value().sizes().vec();
  for (const auto& b : model->named_buffers()) expected[b.key()] = b.value().sizes().vec();
  try {
    model->load(archive);
  } catch (const std::exception& e) {
    const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
    std::string msg = c10_error ? c10_error->what_without_backtrace() : e.what();
    throw InputError(where + ": parameters do not fit the model's config (" + msg.substr(0, msg.find('\n')) + ")");
  }
  const auto check = [&](const std::string& name, const torch::Tensor& t) {
    if (t.sizes().vec() != expected.at(name))
      throw InputError(where + ": parameters do not fit the model's config (" + name + " has shape " +
                       c10::str(t.sizes()) + ", the config needs " + c10::str(c10::IntArrayRef(expected.at(name))) +
                       ")");
  };
  for (const auto& p : model->named_parameters()) check(p.key(), p.value());
  for (const auto& b : model->named_buffers()) check(b.key(), b.value());
  return model;
}

}  // namespace grasp::net
