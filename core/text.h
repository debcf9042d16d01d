// The one text tokeniser of the readers of text formats (Cornell, Jacquard and supplement labels, point clouds,
// calibration and camera files): lines, tokens, trimmed fields and whole numbers, each without locale or regex.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace grasp {

// The lines of `text` ('\n' ends a line, '\r' is dropped; no empty last line for a final newline).
std::vector<std::string> Lines(const std::string& text);
// Tokens separated by white space and by any character of `separators` ("," for "1, 2, 3").
std::vector<std::string> Tokens(const std::string& text, std::string_view separators = "");
// Fields separated by `sep`, each trimmed of spaces and tabs; empty fields kept ("a;;b" -> "a", "", "b").
std::vector<std::string> Fields(const std::string& line, char sep);
// `s` without leading and trailing spaces, tabs and carriage returns.
std::string Trim(const std::string& s);
// Whether `text` holds a NUL or a control character other than tab, line feed and carriage return.
bool LooksBinary(const std::string& text);
// The pieces of `text` between the `sep` characters, as they are (not trimmed), empty ones left out
// ("a,,b," -> "a", "b").
std::vector<std::string> NonEmptyPieces(const std::string& text, char sep);
// printf's formatting into a string, of any length (Printf("%-8s %5.1f", "id", 2.0)).
std::string Printf(const char* format, ...) __attribute__((format(printf, 1, 2)));
// A number as messages show it: printf's %g (six significant digits, no trailing zeros: 0.0275, 1e+06).
std::string ShortNumber(double v);
// The whole of `token` as a double (strtod); false for empty or partly numeric text. NaN and infinities parse.
bool ParseWholeDouble(const std::string& token, double* value);

// The numbers at the start of `text`, separated by white space and by any character of `separators`, up to the
// first token that does not begin with one (stream extraction: "1, 2, x 3" -> 1, 2).
std::vector<double> LeadingNumbers(const std::string& text, std::string_view separators = "");

}  // namespace grasp
