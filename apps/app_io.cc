#include "apps/app_io.h"

#include <iostream>

#include <grasp/core/io_util.h>

namespace grasp::app {

void Emit(const nlohmann::json& j, const std::string& path, int indent) {
  const std::string text = j.dump(indent) + "\n";
  if (!path.empty()) WriteFileAtomic(path, text);
  std::cout << text;
}

}  // namespace grasp::app
