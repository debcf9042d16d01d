// The commands' JSON output (apps/ only): the one header of apps/ that includes nlohmann, so that the verbs can
// print and write the documents the libraries' *_io functions build.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace grasp::app {

// Prints `j` (indented by `indent`) and, when `path` is not empty, also writes it there atomically.
void Emit(const nlohmann::json& j, const std::string& path, int indent = 2);

}  // namespace grasp::app
