// Reading JSON files with errors that name the file.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

namespace grasp {

// Throws InputError naming the path (and the parser's message) when the file is missing or not valid JSON.
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

}  // namespace grasp
