#include "apps/app_util.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <grasp/core/text.h>

namespace grasp::app {

namespace {

// A bad option value. CLI11 turns a validator's message into a ValidationError (its own exit status, 105); this
// error passes through its parser instead, and CLI11_PARSE exits with its status: 2, bad input, like every other.
class BadOptionValue : public CLI::ParseError {
 public:
  explicit BadOptionValue(std::string msg) : CLI::ParseError("BadOptionValue", std::move(msg), 2) {}
};

bool AllDigits(const std::string& s, size_t from) {
  if (from >= s.size()) return false;
  for (size_t i = from; i < s.size(); ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

CLI::Option* Checked(CLI::Option* o, const NumberRange& r, bool integer) {
  const std::string name = o->get_name();
  return o->check(CLI::Validator(
      [name, r, integer](std::string& s) -> std::string {
        const auto bad = [&](const std::string& why) { throw BadOptionValue(name + ": " + why); };
        const std::string kind = integer ? "an integer" : "a number";
        if (integer && !AllDigits(s, s.rfind('-', 0) == 0 || s.rfind('+', 0) == 0 ? 1 : 0))
          bad("must be " + kind + ", got \"" + s + "\"");
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size()) bad("must be " + kind + ", got \"" + s + "\"");
        if (!std::isfinite(v) || errno == ERANGE) bad("must be a finite number, got " + s);
        if (!r.Contains(v)) bad("must be " + r.Describe() + ", got " + ShortNumber(v));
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
        errno = 0;
        char* end = nullptr;
        if (!AllDigits(s, 0) || (std::strtoull(s.c_str(), &end, 10), errno == ERANGE))
          throw BadOptionValue(name + ": must be an integer in [0, 2^64), got \"" + s + "\"");
        return std::string();
      },
      "a seed in [0, 2^64)"));
}

long PeakResidentKb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream v(line.substr(6));
      long kb = 0;
      v >> kb;
      return kb;
    }
  return 0;
}

std::filesystem::path ShippedDataDir() {
  if (const char* env = std::getenv("GRASP_DATA_DIR")) return env;
  return GRASP_SOURCE_DATA_DIR;
}

}  // namespace grasp::app
