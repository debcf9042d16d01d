// Reading JSON files with errors that name the file and the value: "FILE: /json/pointer: reason", the pointer
// (RFC 6901) leading to the offending value, e.g. `rec.json: /views/3/joints_deg/2: must be a number, got an object`.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>

namespace grasp {

// Throws InputError naming the path (and the parser's message) when the file is missing or not valid JSON; where
// the parser stopped inside a value it names that value's pointer too (`f.json: /poses/3/x_mm: not valid JSON: ...`,
// e.g. for 1e999, a number beyond the range of a double, or a NaN, which JSON has not).
nlohmann::json ReadJsonFile(const std::filesystem::path& path);
// The same for text read from elsewhere (a JSON option: `source` is its name, "--marker").
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);

// Numbers larger in magnitude than this are refused wherever a format documents no larger range: no length,
// pixel, angle or count the toolkit reads comes near it, so such a value is a unit slip or a corrupted file.
inline constexpr double kJsonAbsurdMagnitude = 1e9;

// Where a value sits: its source (a file's path, or an option's name) and an RFC 6901 pointer ("" for the whole
// document). Built from a string implicitly, so that readers taking a place still accept a plain file name.
class JsonPlace {
 public:
  JsonPlace() = default;
  JsonPlace(std::string source, std::string pointer = {}) : source_(std::move(source)), pointer_(std::move(pointer)) {}
  JsonPlace(const char* source) : source_(source) {}
  // The member `key` of the object here (escaped: "~" -> "~0", "/" -> "~1"), and entry `i` of the array here.
  JsonPlace Key(const std::string& key) const;
  JsonPlace Index(size_t i) const;
  const std::string& source() const { return source_; }
  const std::string& pointer() const { return pointer_; }
  // "source: /pointer", "source" for the whole document, "/pointer" without a source.
  std::string ToString() const;
  // Throws InputError(ToString() + ": " + reason).
  [[noreturn]] void Fail(const std::string& reason) const;

 private:
  std::string source_;
  std::string pointer_;
};

// A value's type as messages say it: "a string", "a number", "an object", "an array", "true", "false", "null".
std::string JsonKind(const nlohmann::json& v);

// The interval a number must lie in, with how messages say it ("positive", "in [0, 1]").
struct NumberRange {
  double lo = -kJsonAbsurdMagnitude, hi = kJsonAbsurdMagnitude;
  bool lo_open = false, hi_open = false;
  static NumberRange Any(double limit = kJsonAbsurdMagnitude) { return {-limit, limit, false, false}; }
  static NumberRange Positive(double hi = kJsonAbsurdMagnitude) { return {0, hi, true, false}; }
  static NumberRange NonNegative(double hi = kJsonAbsurdMagnitude) { return {0, hi, false, false}; }
  static NumberRange Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static NumberRange AtLeast(double lo, double hi = kJsonAbsurdMagnitude) { return {lo, hi, false, false}; }
  bool Contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  std::string Describe() const;
};

// Whether `text` is a number in `range` (`integer`: a whole number, no fraction or exponent): empty when it is,
// else why not ("must be an integer, got \"1.5\"", "must be a finite number, got nan", "must be zero or positive,
// got -1"). The command's option checks (apps/) and any reader of numbers as text.
std::string NumberTextProblem(const std::string& text, const NumberRange& range, bool integer);
// The same for a seed: a whole number in [0, 2^64).
std::string SeedTextProblem(const std::string& text);

// A value of a JSON document and its place. Every accessor checks the type (and the range) and throws InputError
// "SOURCE: /pointer: must be ..., got ..." naming the exact value; a missing member is named by its own pointer
// ("f.json: /intrinsics/fx: missing"). Holds a reference: the document must outlive it.
class JsonIn {
 public:
  JsonIn(const nlohmann::json& j, JsonPlace at) : j_(&j), at_(std::move(at)) {}
  const nlohmann::json& json() const { return *j_; }
  const JsonPlace& at() const { return at_; }
  [[noreturn]] void Fail(const std::string& reason) const { at_.Fail(reason); }

  bool IsNull() const { return j_->is_null(); }
  // An object; with `keys`, any other member is an error naming it ("unknown key").
  const JsonIn& Object() const;
  const JsonIn& Object(std::initializer_list<const char*> keys) const;
  // An array; with `n`, of exactly n entries (`shape` says them in the message: "[x, y, z]").
  const JsonIn& Array() const;
  const JsonIn& Array(size_t n, const char* shape = nullptr) const;
  size_t size() const { return j_->size(); }

  // Members of an object (which it checks).
  bool Has(const std::string& key) const { return Object().j_->contains(key); }
  JsonIn operator[](const std::string& key) const;           // required
  std::optional<JsonIn> Find(const std::string& key) const;  // nullopt when absent
  std::vector<std::pair<std::string, JsonIn>> Members() const;
  // Entries of an array (which it checks).
  JsonIn operator[](size_t i) const;
  std::vector<JsonIn> Items() const;

  // Leaves.
  bool Bool() const;
  std::string String() const;
  std::string NonEmptyString() const;
  // One of `values`; the message lists them.
  std::string OneOf(std::initializer_list<const char*> values) const;
  // A finite number within `r` (by default of magnitude at most kJsonAbsurdMagnitude).
  double Number(const NumberRange& r = NumberRange::Any()) const;
  // An integer (1 and 1.0 alike) within `r`.
  int Int(const NumberRange& r = NumberRange::Any()) const;
  // A non-negative integer up to 2^64 - 1 (seeds).
  uint64_t Uint64() const;
  // An array of exactly n numbers, each within `r`.
  std::vector<double> Numbers(size_t n, const NumberRange& r = NumberRange::Any(), const char* shape = nullptr) const;
  std::vector<std::string> Strings() const;

  // Optional members: *v is set when `key` is present and left as it is (its documented default) when absent.
  bool Get(const std::string& key, double* v, const NumberRange& r = NumberRange::Any()) const;
  bool Get(const std::string& key, int* v, const NumberRange& r = NumberRange::Any()) const;
  bool Get(const std::string& key, uint64_t* v) const;
  bool Get(const std::string& key, bool* v) const;
  bool Get(const std::string& key, std::string* v) const;

 private:
  const nlohmann::json* j_;
  JsonPlace at_;
};

// Reads the optional fields of a JSON object of known keys: an unknown key, or a value of the wrong type or out of
// range, is an InputError naming the value's pointer. Absent keys leave the target as it is (its documented
// default). Keeps a copy of the object, so a temporary (Sub()) may be passed.
class JsonFields {
 public:
  JsonFields(const nlohmann::json& j, JsonPlace where, std::initializer_list<const char*> keys)
      : j_(j), where_(std::move(where)) {
    In().Object(keys);
  }
  template <typename T>
  void Get(const char* key, T* value) const {
    In().Get(key, value);
  }
  template <typename T>
  void Get(const char* key, T* value, const NumberRange& r) const {
    In().Get(key, value, r);
  }
  bool Has(const char* key) const { return j_.contains(key); }
  // The sub-object under `key`, or an empty object when absent.
  nlohmann::json Sub(const char* key) const { return j_.contains(key) ? j_.at(key) : nlohmann::json::object(); }
  JsonPlace Where(const char* key) const { return where_.Key(key); }
  JsonIn In() const { return JsonIn(j_, where_); }

 private:
  nlohmann::json j_;
  JsonPlace where_;
};

// A file's version tag: the value of "format" (what every file carries), else of "schema" (what files written
// before "format" carry); empty when the file has neither (or they are not strings).
inline std::string FormatTag(const nlohmann::json& j) {
  if (!j.is_object()) return {};
  for (const char* key : {"format", "schema"})
    if (j.contains(key) && j.at(key).is_string()) return j.at(key).get<std::string>();
  return {};
}

// Whether a file without a version key is read (formats that had none at first) or refused.
enum class Untagged { kRefused, kAccepted };

// Throws InputError naming `where` and the key ("f.json: /format: must be \"grasp-x/1\", not \"grasp-y/1\"") unless
// the file's "format" and its older "schema" (each that is present) are the string `expected`; a tag of another type
// is refused, and an untagged file is refused unless `untagged` says otherwise. The one checker of every format.
void CheckFormatTag(const nlohmann::json& j, const std::string& expected, const JsonPlace& where,
                    Untagged untagged = Untagged::kRefused);

}  // namespace grasp
