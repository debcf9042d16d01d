// Reading JSON files with errors that name the file.
#pragma once

#include <algorithm>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>

namespace grasp {

// Throws InputError naming the path (and the parser's message) when the file is missing or not valid JSON.
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

// Reads the optional fields of a JSON object of known keys: an unknown key, or a value of the wrong type, is an
// InputError naming `where` and the key. Absent keys leave the target as it is (its documented default).
class JsonFields {
 public:
  JsonFields(const nlohmann::json& j, std::string where, std::initializer_list<const char*> keys)
      : j_(j), where_(std::move(where)) {
    if (!j.is_object()) throw InputError(where_ + ": expected a JSON object");
    for (const auto& item : j.items())
      if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return item.key() == k; }))
        throw InputError(where_ + ": unknown key \"" + item.key() + "\"");
  }
  template <typename T>
  void Get(const char* key, T* value) const {
    if (!j_.contains(key)) return;
    const nlohmann::json& v = j_.at(key);
    if constexpr (std::is_same_v<T, bool>) {
      if (!v.is_boolean()) throw InputError(where_ + ": \"" + key + "\" must be true or false");
    } else if constexpr (std::is_arithmetic_v<T>) {
      if (!v.is_number()) throw InputError(where_ + ": \"" + key + "\" must be a number");
      if (std::is_integral_v<T> && !v.is_number_integer())
        throw InputError(where_ + ": \"" + key + "\" must be an integer");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!v.is_string()) throw InputError(where_ + ": \"" + key + "\" must be a string");
    }
    *value = v.get<T>();
  }
  // The sub-object under `key`, or an empty object when absent.
  nlohmann::json Sub(const char* key) const { return j_.contains(key) ? j_.at(key) : nlohmann::json::object(); }
  std::string Where(const char* key) const { return where_ + ": " + key; }

 private:
  nlohmann::json j_;  // a copy: callers often pass a temporary (Sub())
  std::string where_;
};

}  // namespace grasp

namespace grasp {

// A file's version tag: the value of "format" (what every file carries), else of "schema" (what files written
// before "format" carry); empty when the file has neither (or they are not strings).
inline std::string FormatTag(const nlohmann::json& j) {
  if (!j.is_object()) return {};
  for (const char* key : {"format", "schema"})
    if (j.contains(key) && j.at(key).is_string()) return j.at(key).get<std::string>();
  return {};
}

// Throws InputError naming `where` unless the file's tag (FormatTag) is `expected`; an untagged file passes when
// `untagged_ok` (formats that had no version key at first).
inline void CheckFormatTag(const nlohmann::json& j, const std::string& expected, const std::string& where,
                           bool untagged_ok) {
  const std::string tag = FormatTag(j);
  if (tag == expected || (tag.empty() && untagged_ok)) return;
  throw InputError(where + ": \"format\" must be \"" + expected + "\"" +
                   (tag.empty() ? std::string(" (the file has none)") : " (the file says \"" + tag + "\")"));
}

}  // namespace grasp
