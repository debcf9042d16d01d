#include "apps/app_util.h"

#include <cstdlib>

namespace grasp::app {

namespace {

// A bad option value. CLI11 turns a validator's message into a ValidationError (its own exit status, 105); this
// error passes through its parser instead, and CLI11_PARSE exits with its status: 2, bad input, like every other.
class BadOptionValue : public CLI::ParseError {
 public:
  explicit BadOptionValue(std::string msg) : CLI::ParseError("BadOptionValue", std::move(msg), 2) {}
};

CLI::Option* Checked(CLI::Option* o, const NumberRange& r, bool integer) {
  const std::string name = o->get_name();
  return o->check(CLI::Validator(
      [name, r, integer](std::string& s) -> std::string {
        if (const std::string why = NumberTextProblem(s, r, integer); !why.empty())
          throw BadOptionValue(name + ": " + why);
        return std::string();
      },
      r.Describe()));
}

}  // namespace

CLI::Option* RealOption(CLI::Option* o, const NumberRange& r) { return Checked(o, r, false); }

CLI::Option* IntOption(CLI::Option* o, const NumberRange& r) { return Checked(o, r, true); }

CLI::Option* SeedOption(CLI::Option* o) {
  const std::string name = o->get_name();
  return o->check(CLI::Validator(
      [name](std::string& s) -> std::string {
        if (const std::string why = SeedTextProblem(s); !why.empty()) throw BadOptionValue(name + ": " + why);
        return std::string();
      },
      "a seed in [0, 2^64)"));
}

std::filesystem::path ShippedDataDir() {
  if (const char* env = std::getenv("GRASP_DATA_DIR")) return env;
  // Installed (cmake --install): PREFIX/bin/grasp finds PREFIX/share/grasp/data; in the build tree, the sources'.
  const std::filesystem::path exe = ThisExecutable();
  if (!exe.empty()) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share" / "grasp" / "data";
    std::error_code ec;
    if (std::filesystem::is_directory(installed, ec)) return installed;
  }
  return GRASP_SOURCE_DATA_DIR;
}

}  // namespace grasp::app
