#include <grasp/core/npy.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <regex>
#include <string>
#include <vector>

#include <grasp/core/io_util.h>

namespace grasp {
namespace {

struct DType {
  int cv_type = -1;
  size_t size = 0;
  bool big_endian = false;
};

DType ParseDescr(const std::string& d, const std::string& where) {
  // '<f4', '>f8', '|u1', '=u2' ...
  if (d.size() < 3) throw InputError(where + ": unsupported dtype '" + d + "'");
  const char order = d[0];
  const std::string kind = d.substr(1);
  DType t;
  t.big_endian = order == '>';
  if (order != '<' && order != '>' && order != '|' && order != '=')
    throw InputError(where + ": unsupported byte order in dtype '" + d + "'");
  if (kind == "f4")
    t = {CV_32F, 4, t.big_endian};
  else if (kind == "f8")
    t = {CV_64F, 8, t.big_endian};
  else if (kind == "u2")
    t = {CV_16U, 2, t.big_endian};
  else if (kind == "i2")
    t = {CV_16S, 2, t.big_endian};
  else if (kind == "u1")
    t = {CV_8U, 1, false};
  else if (kind == "i4")
    t = {CV_32S, 4, t.big_endian};
  else
    throw InputError(where + ": unsupported dtype '" + d +
                     "' (float32, float64, uint16, int16, uint8, int32 are read)");
  return t;
}

}  // namespace

cv::Mat ReadNpy(const std::filesystem::path& path) {
  return NpyFromBytes(ReadTextFile(path) /* binary-safe: the whole file */, path.string());
}

cv::Mat NpyFromBytes(const std::string& bytes, const std::string& where) {
  static const char kMagic[] = "\x93NUMPY";
  if (bytes.size() < 10 || bytes.compare(0, 6, kMagic, 6) != 0) throw InputError(where + ": not an .npy file");
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw InputError(where + ": .npy header cut short");
    for (int i = 0; i < 4; ++i) header_len |= static_cast<size_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    header_start = 12;
  } else {
    throw InputError(where + ": unsupported .npy format version " + std::to_string(major));
  }
  if (header_start + header_len > bytes.size()) throw InputError(where + ": .npy header cut short");
  const std::string header = bytes.substr(header_start, header_len);
  // Compiled once (a std::regex costs more to build than a small file to read).
  static const std::regex kDescr(R"('descr'\s*:\s*'([^']*)')"), kFortran(R"('fortran_order'\s*:\s*(True|False))"),
      kShape(R"('shape'\s*:\s*\(([^)]*)\))"), kNumber(R"(\d+)");
  std::smatch m;
  if (!std::regex_search(header, m, kDescr)) throw InputError(where + ": .npy header has no 'descr'");
  const DType t = ParseDescr(m[1].str(), where);
  if (!std::regex_search(header, m, kFortran)) throw InputError(where + ": .npy header has no 'fortran_order'");
  if (m[1].str() == "True") throw InputError(where + ": Fortran-ordered arrays are not read (save in C order)");
  if (!std::regex_search(header, m, kShape)) throw InputError(where + ": .npy header has no 'shape'");
  std::vector<long long> shape;
  const std::string dims = m[1].str();
  for (std::sregex_iterator it(dims.begin(), dims.end(), kNumber), end; it != end; ++it) {
    const std::string s = it->str();
    if (s.size() > 9) throw InputError(where + ": .npy dimension " + s + " is too large");
    shape.push_back(std::stoll(s));
  }
  if (shape.size() == 3 && shape[2] == 1) shape.pop_back();
  if (shape.size() != 2)
    throw InputError(where + ": .npy array of shape (" + dims + "): a depth image is (H, W) or (H, W, 1)");
  if (shape[0] < 1 || shape[1] < 1 || shape[0] > 100000 || shape[1] > 100000)
    throw InputError(where + ": .npy array of shape (" + dims + ") is not an image size");
  const size_t count = static_cast<size_t>(shape[0]) * static_cast<size_t>(shape[1]);
  const size_t data_start = header_start + header_len;
  if (bytes.size() - data_start < count * t.size)
    throw InputError(where + ": .npy data cut short (" + std::to_string(bytes.size() - data_start) + " bytes, " +
                     std::to_string(count * t.size) + " expected)");
  cv::Mat out(static_cast<int>(shape[0]), static_cast<int>(shape[1]), t.cv_type);
  std::memcpy(out.data, bytes.data() + data_start, count * t.size);
  if (t.big_endian && t.size > 1) {
    for (size_t i = 0; i < count; ++i) std::reverse(out.data + i * t.size, out.data + (i + 1) * t.size);
  }
  return out;
}

void WriteNpy(const std::filesystem::path& path, const cv::Mat& m) {
  if (m.channels() != 1 || (m.depth() != CV_32F && m.depth() != CV_64F))
    throw InputError(path.string() + ": WriteNpy takes a single-channel float matrix");
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  std::string header = std::string("{'descr': '<f") + (m.depth() == CV_32F ? "4" : "8") +
                       "', 'fortran_order': False, 'shape': (" + std::to_string(m.rows) + ", " +
                       std::to_string(m.cols) + "), }";
  // The header, with its 10-byte preamble, pads with spaces to a multiple of 64 and ends in a newline.
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>((header.size() >> 8) & 0xff);
  out += header;
  out.append(reinterpret_cast<const char*>(c.data), c.total() * c.elemSize());
  WriteFileAtomic(path, out);
}

}  // namespace grasp
