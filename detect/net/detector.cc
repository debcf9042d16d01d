#include <grasp/detect/net/detector.h>

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/detect/net/darknet.h>
#include <grasp/detect/net/grasp_loss.h>
#include <grasp/detect/net/model_file.h>

namespace grasp::net {

namespace {

uint32_t Le(const std::string& b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

// A libtorch archive is a zip file of entries, most stored, some deflated (the TorchScript sources under code/).
// libtorch reads it without checking the entries' CRC-32s, and its readers are not hardened against damage: a
// damaged pickle (tests/fuzz_regressions/model/damaged_pickle_segv_in_libtorch.pt) and a damaged deflated source
// (damaged_code_segv_in_libtorch*.pt) each crash it with a SIGSEGV, found by fuzzing. So the bytes are checked here
// before libtorch sees them: ZipEntries reads the directory (every entry inside the file, none overlapping another);
// the grasp_config is read from data.pkl (its CRC-32 checked); then CheckWrittenByGraspTrain compares the archive
// with the one this build writes for that config's network: the same entries with the same sizes (before anything
// is inflated, so that a small file cannot claim gigabytes), every entry but the tensor data byte for byte, the
// tensor data's CRC-32s. libtorch then parses only sources and pickles it wrote itself; what a file can still choose
// is the tensors' values.
struct ZipEntry {
  std::string name;  // without the archive's top folder ("archive/" or the file's stem)
  uint32_t method = 0, crc = 0, size = 0, stored_size = 0;
  size_t data = 0;  // offset of the entry's (stored or deflated) bytes
};

[[noreturn]] void NotAModelArchive(const std::string& where, const std::string& why) {
  throw InputError(where + ": not a readable model archive (" + why + "; corrupted or truncated?)");
}

// The entry's bytes (inflated when deflated). Callers bound e.size first.
std::string EntryBytes(const std::string& b, const ZipEntry& e, const std::string& where) {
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
  if (!whole) NotAModelArchive(where, "entry " + e.name + " does not inflate to its recorded size");
  return out;
}

bool CrcMatches(const char* bytes, size_t size, const ZipEntry& e) {
  return crc32(0, reinterpret_cast<const Bytef*>(bytes), size) == e.crc;
}
bool CrcMatches(const std::string& bytes, const ZipEntry& e) { return CrcMatches(bytes.data(), bytes.size(), e); }

std::vector<ZipEntry> ZipEntries(const std::string& b, const std::string& where) {
  const auto bad = [&](const std::string& why) { NotAModelArchive(where, why); };
  if (b.size() < 22) bad("too short for a zip archive");
  size_t eocd = std::string::npos;
  for (size_t i = b.size() - 22, n = 0; n <= 65535; --i, ++n) {
    if (Le(b, i, 4) == 0x06054b50) {
      eocd = i;
      break;
    }
    if (i == 0) break;
  }
  if (eocd == std::string::npos) bad("no zip directory");
  const size_t entries = Le(b, eocd + 10, 2), cd_size = Le(b, eocd + 12, 4), cd_at = Le(b, eocd + 16, 4);
  if (entries == 0xFFFF || cd_at == 0xFFFFFFFF) bad("a zip64 archive, which grasp train does not write");
  if (cd_at + cd_size > eocd) bad("the zip directory lies outside the file");
  std::vector<ZipEntry> out;
  std::vector<std::pair<size_t, size_t>> spans;  // each entry's local header to the end of its data
  size_t at = cd_at;
  for (size_t k = 0; k < entries; ++k) {
    if (at + 46 > cd_at + cd_size || Le(b, at, 4) != 0x02014b50) bad("damaged zip directory");
    ZipEntry e;
    e.method = Le(b, at + 10, 2), e.crc = Le(b, at + 16, 4), e.stored_size = Le(b, at + 20, 4);
    e.size = Le(b, at + 24, 4);
    const size_t name_len = Le(b, at + 28, 2), entry_end = at + 46 + name_len + Le(b, at + 30, 2) + Le(b, at + 32, 2);
    const size_t local = Le(b, at + 42, 4);
    if (entry_end > cd_at + cd_size) bad("damaged zip directory");
    const std::string full = b.substr(at + 46, name_len);
    at = entry_end;
    const size_t slash = full.find('/');
    if (slash == std::string::npos || slash == 0) bad("entry " + full + " lies outside the archive's folder");
    e.name = full.substr(slash + 1);
    if (e.method != 0 && e.method != 8)
      bad("entry " + e.name + " is compressed with method " + std::to_string(e.method));
    if (e.method == 0 && e.stored_size != e.size) bad("entry " + e.name + " is stored with two sizes");
    if (local + 30 > cd_at || Le(b, local, 4) != 0x04034b50) bad("entry " + e.name + " has no header");
    e.data = local + 30 + Le(b, local + 26, 2) + Le(b, local + 28, 2);
    if (e.data + e.stored_size > cd_at) bad("entry " + e.name + " is cut short");
    spans.emplace_back(local, e.data + e.stored_size);
    out.push_back(std::move(e));
  }
  std::sort(spans.begin(), spans.end());
  for (size_t k = 1; k < spans.size(); ++k)
    if (spans[k].first < spans[k - 1].second) bad("two entries overlap");
  return out;
}

const ZipEntry* Find(const std::vector<ZipEntry>& entries, const std::string& name) {
  for (const ZipEntry& e : entries)
    if (e.name == name) return &e;
  return nullptr;
}

// The grasp_config string as the archive's pickle (data.pkl, libtorch's pickler, protocol 2) holds it: the key as a
// BINUNICODE ('X', 4-byte little-endian length, UTF-8), a memo op (BINPUT 'q' + 1 byte, LONG_BINPUT 'r' + 4 bytes)
// or none, then the value as a BINUNICODE. Empty when the pickle holds no such key.
std::string GraspConfigFromPickle(const std::string& pkl) {
  static const std::string key = std::string("X\x0c\0\0\0", 5) + "grasp_config";
  for (size_t at = pkl.find(key); at != std::string::npos; at = pkl.find(key, at + 1)) {
    size_t v = at + key.size();
    if (v < pkl.size() && pkl[v] == 'q') v += 2;
    else if (v < pkl.size() && pkl[v] == 'r') v += 5;
    if (v + 5 > pkl.size() || pkl[v] != 'X') continue;
    const size_t len = Le(pkl, v + 1, 4);
    if (len > pkl.size() - (v + 5)) continue;
    return pkl.substr(v + 5, len);
  }
  return {};
}

// The grasp_config of an archive, from its data.pkl (stored, as libtorch writes it; CRC-32 checked).
std::string ArchiveGraspConfig(const std::string& b, const std::vector<ZipEntry>& entries, const std::string& where) {
  const ZipEntry* pkl = Find(entries, "data.pkl");
  if (!pkl) NotAModelArchive(where, "no data.pkl entry");
  if (pkl->method != 0) NotAModelArchive(where, "entry data.pkl is compressed; libtorch stores it");
  const std::string bytes = EntryBytes(b, *pkl, where);
  if (!CrcMatches(bytes, *pkl)) NotAModelArchive(where, "entry data.pkl is damaged: its CRC-32 does not match");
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

// What this build writes for a network with a grasp_config string: the entries (names, sizes, compression,
// CRC-32s) and the bytes of every entry but the tensor data (a few tens of KB; the tensor data is not kept).
struct ReferenceArchive {
  std::vector<ZipEntry> entries;
  std::map<std::string, std::string> contents;
};

bool IsTensorData(const ZipEntry& e) { return e.name.rfind("data/", 0) == 0; }

std::shared_ptr<const ReferenceArchive> MakeReference(const std::string& config, const GraspNetConfig& net) {
  GraspNet model(net);
  torch::serialize::OutputArchive archive;
  FillModelArchive(archive, model, config);
  std::string bytes;
  archive.save_to([&](const void* data, size_t size) -> size_t {
    bytes.append(static_cast<const char*>(data), size);
    return size;
  });
  auto ref = std::make_shared<ReferenceArchive>();
  ref->entries = ZipEntries(bytes, "the reference archive");
  for (const ZipEntry& e : ref->entries)
    if (!IsTensorData(e)) ref->contents[e.name] = EntryBytes(bytes, e, "the reference archive");
  return ref;
}

// The reference for this config, made once per process and config (writing one costs a network's construction and
// libtorch's compressor, ~20 MB of buffers under AddressSanitizer); the last few are kept.
std::shared_ptr<const ReferenceArchive> ReferenceFor(const std::string& config, const GraspNetConfig& net) {
  static std::mutex mutex;
  static std::vector<std::pair<std::string, std::shared_ptr<const ReferenceArchive>>> recent;  // newest last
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
  std::shared_ptr<const ReferenceArchive> ref = MakeReference(config, net);
  std::lock_guard<std::mutex> lock(mutex);
  recent.emplace_back(config, ref);
  if (recent.size() > 4) recent.erase(recent.begin());
  return ref;
}

// The file's entries against the reference's: the same names, each the same size and compression; then the tensor
// data (data/<n>) by its CRC-32, every other entry byte for byte.
void CheckWrittenByGraspTrain(const std::string& b, const std::vector<ZipEntry>& entries, const ReferenceArchive& ref,
                              const std::string& where) {
  const auto other = [&](const std::string& why) {
    throw InputError(where + ": not a model archive written by grasp train for the network its grasp_config "
                     "describes (" + why + "; written by another program or another libtorch, or damaged)");
  };
  for (const ZipEntry& e : entries)
    if (!Find(ref.entries, e.name)) other("entry " + e.name + " is not one grasp train writes");
  for (const ZipEntry& w : ref.entries) {
    const ZipEntry* e = Find(entries, w.name);
    if (!e) other("entry " + w.name + " is missing");
    if (IsTensorData(w) && e->size != w.size)
      throw InputError(where + ": parameters do not fit the model's config (tensor data " + w.name + " holds " +
                       std::to_string(e->size) + " bytes, the config's network " + std::to_string(w.size) + ")");
    if (e->size != w.size || e->method != w.method) other("entry " + w.name + " differs");
  }
  // Every name is one of the reference's and every one of those is here: more entries means a name twice, and
  // libtorch might read the copy not checked below.
  if (entries.size() != ref.entries.size())
    other(std::to_string(entries.size()) + " entries where grasp train writes " + std::to_string(ref.entries.size()));
  const auto damaged = [&](const ZipEntry& e) {
    NotAModelArchive(where, "entry " + e.name + " is damaged: its CRC-32 does not match");
  };
  for (const ZipEntry& w : ref.entries) {
    const ZipEntry& e = *Find(entries, w.name);
    if (e.method == 0) {  // checked where it lies, not copied (the tensor data: megabytes)
      if (!CrcMatches(b.data() + e.data, e.size, e)) damaged(e);
      if (!IsTensorData(w) && b.compare(e.data, e.size, ref.contents.at(w.name)) != 0)
        other("entry " + w.name + " differs");
      continue;
    }
    const std::string got = EntryBytes(b, e, where);  // its size is the reference's: bounded
    if (!CrcMatches(got, e)) damaged(e);
    if (!IsTensorData(w) && got != ref.contents.at(w.name)) other("entry " + w.name + " differs");
  }
}

}  // namespace

void SaveModel(const std::filesystem::path& path, GraspNet& model, const ModelMeta& meta) {
  torch::serialize::OutputArchive archive;
  FillModelArchive(archive, model, ToJson(meta).dump());
  SaveArchiveAtomic(archive, path);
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

GraspNet LoadModel(const std::filesystem::path& path, ModelMeta* meta) {
  const std::string where = path.string();
  if (!std::filesystem::is_regular_file(path)) throw InputError(where + ": model file not found");
  const std::string bytes = ReadTextFile(path);
  const std::vector<ZipEntry> entries = ZipEntries(bytes, where);
  const std::string config = ArchiveGraspConfig(bytes, entries, where);
  const std::string config_where = where + ": grasp_config";
  *meta = ModelMetaFromJson(ParseJsonText(config, config_where), config_where);
  CheckWrittenByGraspTrain(bytes, entries, *ReferenceFor(config, meta->net), where);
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

Detector::Detector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) { impl_->model->eval(); }
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;
Detector::~Detector() = default;

Detector MakeDetector(GraspNet model, ModelMeta meta) {
  return Detector(std::make_unique<Detector::Impl>(Detector::Impl{std::move(model), std::move(meta)}));
}

Detector::Impl& ImplOf(Detector& d) { return *d.impl_; }
GraspNet& DetectorModel(Detector& det) { return ImplOf(det).model; }

Detector Detector::Load(const std::filesystem::path& path) {
  ModelMeta meta;
  GraspNet m = LoadModel(path, &meta);
  return MakeDetector(std::move(m), meta);
}

const ModelMeta& Detector::meta() const { return impl_->meta; }

void Detector::Save(const std::filesystem::path& path, const ModelMeta& meta) {
  if (ToJson(meta.net) != ToJson(impl_->meta.net))
    throw InputError(path.string() + ": the description's network differs from the model's");
  SaveModel(path, impl_->model, meta);
  impl_->meta = meta;
}

Detection Detector::Detect(const cv::Mat& bgr, const cv::Mat& depth_m, const DetectOptions& opt) {
  return DetectEncoded(EncodeRgbd(bgr, depth_m, impl_->meta.encoding), opt);
}

Detection Detector::DetectEncoded(const cv::Mat& encoded, const DetectOptions& opt) {
  torch::NoGradGuard ng;
  const FrameInput in = FrameToInput(encoded, impl_->meta.augment, 32);
  const GraspNetOutput out = impl_->model->forward(EncodedToTensor({in.image}));
  std::vector<GraspRect> all = DecodeGrasps(out, 0, impl_->meta.net, 32.0);
  const double inv = 1.0 / in.scale;
  const double w = encoded.cols, h = encoded.rows;
  std::vector<GraspRect> inside;
  for (GraspRect r : all) {
    r.x *= inv, r.y *= inv, r.w *= inv, r.h *= inv;
    if (r.x >= 0 && r.y >= 0 && r.x < w && r.y < h) inside.push_back(r);  // the padding holds no frame
  }
  NmsOptions nms = opt.nms;
  nms.max_keep = std::max(1, opt.max_candidates);
  Detection d;
  for (const GraspRect& r : RotatedNms(inside, nms))
    if (d.ranked.empty() || r.score >= opt.candidate_threshold) d.ranked.push_back(r);
  d.candidates = 0;
  for (const GraspRect& r : d.ranked) d.candidates += r.score >= opt.candidate_threshold;
  return d;
}

}  // namespace grasp::net
