// MATLAB level-5 .mat files (what GraspNet's meta.mat and many datasets' calibration files are): the numeric
// arrays among their variables, compressed (zlib) or not. Cells, structs, strings and sparse arrays are listed as
// skipped, not read.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace grasp {

struct MatArray {
  std::vector<int> dims;       // MATLAB's dimensions (at least two)
  std::vector<double> values;  // column-major, as MATLAB stores them (element (i, j, k) at i + d0 (j + d1 k))
  double At(int i, int j, int k = 0) const;  // throws std::out_of_range
};

struct MatFile {
  std::map<std::string, MatArray> arrays;
  std::vector<std::string> skipped;  // names of variables of other classes
  // The array `name`; throws InputError naming the file and the variable when it is absent.
  const MatArray& Get(const std::string& name) const;
  std::string path;
};

// Throws InputError naming the file (and the variable) when it is not a level-5 MAT file, is cut short, or holds a
// malformed element.
MatFile ReadMatFile(const std::filesystem::path& path);
// The same for a file's bytes already read, `where` naming it in errors; ReadMatFile reads through it.
MatFile MatFileFromBytes(const std::string& bytes, const std::string& where);

}  // namespace grasp
