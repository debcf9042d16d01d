// The JSON of a camera file (camera_file_io.h): the keys the format defines, the notes it keeps, and the checks of
// every value.
#include <grasp/core/camera_file_io.h>

#include <algorithm>
#include <array>
#include <iterator>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp {
namespace {

const char* const kDefinedKeys[] = {"format",     "schema",    "fx",     "fy",         "cx",
                                    "cy",         "width",     "height", "distortion", "depth_scale_m_per_unit",
                                    "depth_kind", "intrinsics"};

}  // namespace

nlohmann::json ToJson(const CameraFile& c) {
  nlohmann::json j = ToJson(c.intrinsics);
  j["format"] = kCameraFormat;
  if (c.distortion) j["distortion"] = *c.distortion;
  if (c.depth_scale_m_per_unit) j["depth_scale_m_per_unit"] = *c.depth_scale_m_per_unit;
  j["depth_kind"] = ToString(c.depth_kind);
  j["intrinsics"] = ToString(c.source);
  for (const auto& [k, v] : c.notes) j[k] = v;
  return j;
}

CameraFile CameraFileFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  j.Object();
  CameraFile c;
  for (const auto& [key, value] : j.Members()) {
    if (std::find(std::begin(kDefinedKeys), std::end(kDefinedKeys), key) != std::end(kDefinedKeys)) continue;
    if (!value.json().is_string())
      value.Fail("unknown key holding " + JsonKind(value.json()) + " (only text notes may be added to a camera file)");
    c.notes[key] = value.String();
  }
  CheckFormatTag(json, kCameraFormat, where, Untagged::kAccepted);
  c.intrinsics = IntrinsicsFromJson(j);
  if (const auto d = j.Find("distortion")) {
    const char* shape = "[k1, k2, p1, p2] or [k1, k2, p1, p2, k3]";
    d->Array();
    if (d->size() != 4 && d->size() != 5) d->Array(5, shape);
    std::array<double, 5> k{0, 0, 0, 0, 0};
    // Coefficients of either sign; all zero is no distortion. Beyond 100 no lens is described.
    for (size_t i = 0; i < d->size(); ++i) k[i] = (*d)[i].Number(NumberRange::Any(100));
    c.distortion = k;
  }
  if (const auto s = j.Find("depth_scale_m_per_unit"))
    c.depth_scale_m_per_unit = s->Number(NumberRange::Positive(1000));
  if (const auto k = j.Find("depth_kind"))
    c.depth_kind = k->OneOf({"z", "range"}) == "z" ? DepthKind::kZ : DepthKind::kRange;
  if (const auto s = j.Find("intrinsics"))
    c.source =
        s->OneOf({"calibrated", "nominal"}) == "nominal" ? IntrinsicsSource::kNominal : IntrinsicsSource::kCalibrated;
  return c;
}

CameraFile LoadCameraFile(const std::filesystem::path& path) {
  return CameraFileFromJson(ReadJsonFile(path), path.string());
}

}  // namespace grasp
