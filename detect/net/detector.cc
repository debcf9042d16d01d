#include <grasp/detect/net/detector.h>

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <map>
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

// A libtorch archive is a zip file of stored (uncompressed) entries; libtorch reads it without checking the entries'
// CRC-32s, and some damaged archives crash it (a SIGSEGV in its TorchScript type parser, found by fuzzing:
// tests/fuzz_regressions/model/). Every stored entry's CRC-32 is checked here first, so that a damaged or cut file is
// an InputError naming it. (An archive made to crash libtorch with correct checksums is beyond this: a model file is
// trusted input, as PyTorch's own documentation says of its files.)
void CheckArchiveIntegrity(const std::string& b, const std::string& where) {
  const auto bad = [&](const std::string& why) {
    throw InputError(where + ": not a readable model archive (" + why + "; corrupted or truncated?)");
  };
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
  if (entries == 0xFFFF || cd_at == 0xFFFFFFFF) return;  // zip64 (beyond 4 GB): left to libtorch
  if (cd_at + cd_size > eocd) bad("the zip directory lies outside the file");
  size_t at = cd_at;
  for (size_t e = 0; e < entries; ++e) {
    if (at + 46 > cd_at + cd_size || Le(b, at, 4) != 0x02014b50) bad("damaged zip directory");
    const uint32_t method = Le(b, at + 10, 2), crc = Le(b, at + 16, 4), size = Le(b, at + 20, 4);
    const size_t name_len = Le(b, at + 28, 2), entry_end = at + 46 + name_len + Le(b, at + 30, 2) + Le(b, at + 32, 2);
    const size_t local = Le(b, at + 42, 4);
    if (entry_end > cd_at + cd_size) bad("damaged zip directory");
    const std::string name = b.substr(at + 46, name_len);
    at = entry_end;
    if (method != 0 || size == 0xFFFFFFFF || local == 0xFFFFFFFF) continue;  // compressed or zip64: not checked
    if (local + 30 > cd_at || Le(b, local, 4) != 0x04034b50) bad("entry " + name + " has no header");
    const size_t data = local + 30 + Le(b, local + 26, 2) + Le(b, local + 28, 2);
    if (data + size > cd_at) bad("entry " + name + " is cut short");
    if (crc32(0, reinterpret_cast<const Bytef*>(b.data() + data), size) != crc)
      bad("entry " + name + " is damaged: its CRC-32 does not match");
  }
}

}  // namespace

void SaveModel(const std::filesystem::path& path, GraspNet& model, const ModelMeta& meta) {
  torch::serialize::OutputArchive archive;
  model->save(archive);
  archive.write("grasp_config", c10::IValue(ToJson(meta).dump()));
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
  // libtorch reports a damaged archive with c10::Error, and a damaged pickle inside it with torch::jit::ErrorReport
  // (found by fuzzing: tests/fuzz_regressions/model/); both are std::exception.
  const std::string bytes = ReadTextFile(path);
  CheckArchiveIntegrity(bytes, where);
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
  if (!found || !v.isString())
    throw InputError(where + ": model archive has no grasp_config entry (not written by grasp train)");
  const std::string config_where = where + ": grasp_config";
  *meta = ModelMetaFromJson(ParseJsonText(v.toStringRef(), config_where), config_where);
  GraspNet model(meta->net);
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
