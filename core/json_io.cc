#include <grasp/core/json_io.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <limits>

#include <grasp/core/text.h>

namespace grasp {

namespace {

std::string Num(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string Escape(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

// Where the parser is while it reads: one frame per open object or array, for a message naming the value that
// failed to parse.
struct ParseTrail {
  struct Frame {
    bool array = false;
    size_t index = 0;
    std::optional<std::string> key;
  };
  std::vector<Frame> frames;

  void Completed() {  // a value of the innermost container is complete
    if (frames.empty()) return;
    if (frames.back().array)
      ++frames.back().index;
    else
      frames.back().key.reset();
  }
  std::string Pointer() const {
    std::string p;
    for (const Frame& f : frames) {
      if (f.array) {
        p += "/" + std::to_string(f.index);
      } else {
        if (!f.key) break;
        p += "/" + Escape(*f.key);
      }
    }
    return p;
  }
};

// nlohmann's message without its "[json.exception.parse_error.101] " prefix.
std::string ParserMessage(const nlohmann::json::exception& e) {
  std::string m = e.what();
  if (m.rfind("[json.exception.", 0) == 0) {
    const size_t close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
  }
  return m;
}

}  // namespace

nlohmann::json ParseJsonText(const std::string& text, const std::string& source) {
  ParseTrail trail;
  using E = nlohmann::json::parse_event_t;
  const nlohmann::json::parser_callback_t track = [&trail](int, E event, nlohmann::json& parsed) {
    switch (event) {
      case E::object_start:
        trail.frames.push_back({false, 0, std::nullopt});
        break;
      case E::array_start:
        trail.frames.push_back({true, 0, std::nullopt});
        break;
      case E::key:
        trail.frames.back().key = parsed.get<std::string>();
        break;
      case E::object_end:
      case E::array_end:
        trail.frames.pop_back();
        trail.Completed();
        break;
      case E::value:
        trail.Completed();
        break;
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, track);
  } catch (const nlohmann::json::exception& e) {
    std::string m = ParserMessage(e);
    if (e.id == 406) m += " (beyond the range of a double)";
    JsonPlace(source, trail.Pointer()).Fail("not valid JSON: " + m);
  }
}

std::string JsonPlace::ToString() const {
  if (pointer_.empty()) return source_;
  if (source_.empty()) return pointer_;
  return source_ + ": " + pointer_;
}

JsonPlace JsonPlace::Key(const std::string& key) const { return {source_, pointer_ + "/" + Escape(key)}; }

JsonPlace JsonPlace::Index(size_t i) const { return {source_, pointer_ + "/" + std::to_string(i)}; }

void JsonPlace::Fail(const std::string& reason) const {
  const std::string at = ToString();
  throw InputError(at.empty() ? reason : at + ": " + reason);
}

std::string JsonKind(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::boolean:
      return v.get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::discarded:
      return "nothing";
    default:
      return "a number";
  }
}

std::string NumberRange::Describe() const {
  const bool huge_hi = hi >= kJsonAbsurdMagnitude && !hi_open;
  if (lo == 0 && lo_open && huge_hi) return "positive";
  if (lo == 0 && !lo_open && huge_hi) return "zero or positive";
  if (-lo == hi && !lo_open && !hi_open) return "of magnitude at most " + Num(hi);
  if (huge_hi) return std::string(lo_open ? "above " : "at least ") + Num(lo);
  return std::string("in ") + (lo_open ? "(" : "[") + Num(lo) + ", " + Num(hi) + (hi_open ? ")" : "]");
}

namespace {

bool AllDigits(const std::string& s, size_t from) {
  if (from >= s.size()) return false;
  for (size_t i = from; i < s.size(); ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

}  // namespace

std::string NumberTextProblem(const std::string& s, const NumberRange& r, bool integer) {
  const std::string kind = integer ? "an integer" : "a number";
  if (integer && !AllDigits(s, s.rfind('-', 0) == 0 || s.rfind('+', 0) == 0 ? 1 : 0))
    return "must be " + kind + ", got \"" + s + "\"";
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) return "must be " + kind + ", got \"" + s + "\"";
  if (!std::isfinite(v) || errno == ERANGE) return "must be a finite number, got " + s;
  if (!r.Contains(v)) return "must be " + r.Describe() + ", got " + ShortNumber(v);
  return "";
}

std::string SeedTextProblem(const std::string& s) {
  errno = 0;
  char* end = nullptr;
  if (!AllDigits(s, 0) || (std::strtoull(s.c_str(), &end, 10), errno == ERANGE))
    return "must be an integer in [0, 2^64), got \"" + s + "\"";
  return "";
}

const JsonIn& JsonIn::Object() const {
  if (!j_->is_object()) Fail("must be an object, got " + JsonKind(*j_));
  return *this;
}

const JsonIn& JsonIn::Object(std::initializer_list<const char*> keys) const {
  Object();
  for (const auto& item : j_->items())
    if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return item.key() == k; }))
      at_.Key(item.key()).Fail("unknown key");
  return *this;
}

const JsonIn& JsonIn::Array() const {
  if (!j_->is_array()) Fail("must be an array, got " + JsonKind(*j_));
  return *this;
}

const JsonIn& JsonIn::Array(size_t n, const char* shape) const {
  const std::string want = shape ? std::string(shape) : "an array of " + std::to_string(n);
  if (!j_->is_array()) Fail("must be " + want + ", got " + JsonKind(*j_));
  if (j_->size() != n) Fail("must be " + want + ", got " + std::to_string(j_->size()) + " entries");
  return *this;
}

JsonIn JsonIn::operator[](const std::string& key) const {
  Object();
  const auto it = j_->find(key);
  if (it == j_->end()) at_.Key(key).Fail("missing");
  return JsonIn(*it, at_.Key(key));
}

std::optional<JsonIn> JsonIn::Find(const std::string& key) const {
  Object();
  const auto it = j_->find(key);
  if (it == j_->end()) return std::nullopt;
  return JsonIn(*it, at_.Key(key));
}

std::vector<std::pair<std::string, JsonIn>> JsonIn::Members() const {
  Object();
  std::vector<std::pair<std::string, JsonIn>> out;
  for (auto it = j_->begin(); it != j_->end(); ++it) out.emplace_back(it.key(), JsonIn(it.value(), at_.Key(it.key())));
  return out;
}

JsonIn JsonIn::operator[](size_t i) const {
  Array();
  if (i >= j_->size()) at_.Index(i).Fail("missing (the array has " + std::to_string(j_->size()) + " entries)");
  return JsonIn((*j_)[i], at_.Index(i));
}

std::vector<JsonIn> JsonIn::Items() const {
  Array();
  std::vector<JsonIn> out;
  for (size_t i = 0; i < j_->size(); ++i) out.emplace_back((*j_)[i], at_.Index(i));
  return out;
}

bool JsonIn::Bool() const {
  if (!j_->is_boolean()) Fail("must be true or false, got " + JsonKind(*j_));
  return j_->get<bool>();
}

std::string JsonIn::String() const {
  if (!j_->is_string()) Fail("must be a string, got " + JsonKind(*j_));
  return j_->get<std::string>();
}

std::string JsonIn::NonEmptyString() const {
  std::string s = String();
  if (s.empty()) Fail("must not be empty");
  return s;
}

std::string JsonIn::OneOf(std::initializer_list<const char*> values) const {
  std::string list;
  for (const char* v : values) list += std::string(list.empty() ? "" : " or ") + "\"" + v + "\"";
  if (!j_->is_string()) Fail("must be " + list + ", got " + JsonKind(*j_));
  const std::string s = j_->get<std::string>();
  if (std::none_of(values.begin(), values.end(), [&](const char* v) { return s == v; }))
    Fail("must be " + list + ", not \"" + s + "\"");
  return s;
}

double JsonIn::Number(const NumberRange& r) const {
  if (!j_->is_number()) Fail("must be a number, got " + JsonKind(*j_));
  const double v = j_->get<double>();
  if (!std::isfinite(v)) Fail("must be a finite number, got " + Num(v));
  if (!r.Contains(v)) Fail("must be " + r.Describe() + ", got " + Num(v));
  return v;
}

int JsonIn::Int(const NumberRange& r) const {
  if (!j_->is_number()) Fail("must be an integer, got " + JsonKind(*j_));
  const double v = j_->get<double>();
  if (!std::isfinite(v) || v != std::floor(v)) Fail("must be an integer, got " + Num(v));
  NumberRange in = r;
  in.lo = std::max(in.lo, static_cast<double>(std::numeric_limits<int>::min()));
  in.hi = std::min(in.hi, static_cast<double>(std::numeric_limits<int>::max()));
  if (!in.Contains(v)) Fail("must be an integer " + in.Describe() + ", got " + Num(v));
  return j_->is_number_integer() ? j_->get<int>() : static_cast<int>(v);
}

uint64_t JsonIn::Uint64() const {
  if (j_->is_number_unsigned()) return j_->get<uint64_t>();
  if (j_->is_number_integer()) Fail("must be an integer of at least 0, got " + std::to_string(j_->get<int64_t>()));
  if (!j_->is_number()) Fail("must be a non-negative integer, got " + JsonKind(*j_));
  const double v = j_->get<double>();
  // Integral floats are exact up to 2^53.
  if (!std::isfinite(v) || v != std::floor(v) || v < 0 || v > 9007199254740992.0)
    Fail("must be a non-negative integer, got " + Num(v));
  return static_cast<uint64_t>(v);
}

std::vector<double> JsonIn::Numbers(size_t n, const NumberRange& r, const char* shape) const {
  Array(n, shape);
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) out.push_back((*this)[i].Number(r));
  return out;
}

std::vector<std::string> JsonIn::Strings() const {
  std::vector<std::string> out;
  for (const JsonIn& s : Items()) out.push_back(s.String());
  return out;
}

bool JsonIn::Get(const std::string& key, double* v, const NumberRange& r) const {
  const auto m = Find(key);
  if (m) *v = m->Number(r);
  return m.has_value();
}

bool JsonIn::Get(const std::string& key, int* v, const NumberRange& r) const {
  const auto m = Find(key);
  if (m) *v = m->Int(r);
  return m.has_value();
}

bool JsonIn::Get(const std::string& key, uint64_t* v) const {
  const auto m = Find(key);
  if (m) *v = m->Uint64();
  return m.has_value();
}

bool JsonIn::Get(const std::string& key, bool* v) const {
  const auto m = Find(key);
  if (m) *v = m->Bool();
  return m.has_value();
}

bool JsonIn::Get(const std::string& key, std::string* v) const {
  const auto m = Find(key);
  if (m) *v = m->String();
  return m.has_value();
}

void CheckFormatTag(const nlohmann::json& j, const std::string& expected, const JsonPlace& where, Untagged untagged) {
  if (!j.is_object()) where.Fail("must be a JSON object, got " + JsonKind(j));
  if (!j.contains("format") && !j.contains("schema")) {
    if (untagged == Untagged::kAccepted) return;
    where.Key("format").Fail("missing (expected \"" + expected + "\")");
  }
  // Both keys when both are there: a file may not say two things of itself.
  for (const char* key : {"format", "schema"}) {
    if (!j.contains(key)) continue;
    const nlohmann::json& tag = j.at(key);
    if (!tag.is_string()) where.Key(key).Fail("must be \"" + expected + "\", got " + JsonKind(tag));
    if (tag.get<std::string>() != expected)
      where.Key(key).Fail("must be \"" + expected + "\", not \"" + tag.get<std::string>() + "\"");
  }
}

}  // namespace grasp
