// The JSON of a calibration target (markers_io.h): written with only the keys its kind uses, read with every key
// checked.
#include <grasp/calibrate/markers_io.h>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>

namespace grasp::calibrate {

nlohmann::json ToJson(const MarkerSpec& m) {
  nlohmann::json j = {{"kind", ToString(m.kind)}, {"cols", m.cols}, {"rows", m.rows}, {"square_m", m.square_m}};
  if (m.kind == MarkerKind::kCharuco) j["marker_m"] = m.marker_m;
  if (m.kind == MarkerKind::kCharuco || m.kind == MarkerKind::kAruco || m.kind == MarkerKind::kAprilTag)
    j["dictionary"] = m.dictionary;
  if (m.kind == MarkerKind::kAruco || m.kind == MarkerKind::kAprilTag) j["marker_id"] = m.marker_id;
  return j;
}

MarkerSpec MarkerSpecFromJson(const JsonIn& j) {
  j.Object({"kind", "cols", "rows", "square_m", "marker_m", "dictionary", "marker_id"});
  MarkerSpec m;
  const JsonIn kind = j["kind"];
  m.kind = MarkerKindFromString(kind.String(), kind.at().ToString());
  j.Get("cols", &m.cols, NumberRange::Closed(2, 1000));
  j.Get("rows", &m.rows, NumberRange::Closed(2, 1000));
  // Metres: a board of 10 m squares is millimetres misread.
  j.Get("square_m", &m.square_m, NumberRange::Positive(10));
  j.Get("marker_m", &m.marker_m, NumberRange::Positive(10));
  j.Get("marker_id", &m.marker_id, NumberRange::Closed(-1, 1e6));  // -1: the first marker found
  if (const auto d = j.Find("dictionary")) {
    m.dictionary = d->String();
    if (!IsMarkerDictionary(m.dictionary)) d->Fail("unknown dictionary \"" + m.dictionary + "\"");
  } else if (m.kind == MarkerKind::kAprilTag) {
    m.dictionary = "DICT_APRILTAG_36h11";
  }
  if (m.kind == MarkerKind::kCharuco && !(m.marker_m < m.square_m))
    j.at().Key(j.Has("marker_m") ? "marker_m" : "square_m").Fail("marker_m must be smaller than square_m");
  if (m.kind == MarkerKind::kAprilTag && m.dictionary.rfind("DICT_APRILTAG", 0) != 0)
    j.at().Key("dictionary").Fail("an AprilTag needs a DICT_APRILTAG_* dictionary, not " + m.dictionary);
  m.Check(j.at().ToString());
  return m;
}

MarkerSpec MarkerSpecFromJson(const nlohmann::json& j, const JsonPlace& where) {
  return MarkerSpecFromJson(JsonIn(j, where));
}

MarkerSpec MarkerSpecFromText(const std::string& text, const std::string& source) {
  return MarkerSpecFromJson(ParseJsonText(text, source), source);
}

}  // namespace grasp::calibrate
