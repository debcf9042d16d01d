#include <grasp/core/mat_file.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <zlib.h>

#include <grasp/core/io_util.h>

namespace grasp {
namespace {

// Element data types (the MAT-File Format, table 1-1) and array classes (table 1-3).
enum : uint32_t {
  miINT8 = 1,
  miUINT8 = 2,
  miINT16 = 3,
  miUINT16 = 4,
  miINT32 = 5,
  miUINT32 = 6,
  miSINGLE = 7,
  miDOUBLE = 9,
  miINT64 = 12,
  miUINT64 = 13,
  miMATRIX = 14,
  miCOMPRESSED = 15,
};
enum : uint32_t { mxDOUBLE = 6, mxUINT64 = 15 };
constexpr size_t kMaxInflated = size_t{1} << 30;  // a 1 GB variable is not metadata: refuse rather than allocate

struct Reader {
  const std::string& where;
  const uint8_t* p;
  size_t n;
  size_t at = 0;
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(where + ": " + what + " (byte " + std::to_string(at) + ")");
  }
  uint32_t U32() {
    if (at + 4 > n) Fail("cut short");
    uint32_t v;
    std::memcpy(&v, p + at, 4);
    at += 4;
    return v;
  }
  // One data element: its type and a view of its bytes; advances past its padding.
  std::pair<uint32_t, std::string_view> Element(bool pad = true) {
    const uint32_t first = U32();
    if (first >> 16) {  // small data element: type and size in one word, up to 4 bytes of data in the next
      const uint32_t type = first & 0xffff, size = first >> 16;
      if (size > 4 || at + 4 > n) Fail("malformed small data element");
      std::string_view data(reinterpret_cast<const char*>(p + at), size);
      at += 4;
      return {type, data};
    }
    const uint32_t size = U32();
    if (size > n - at) Fail("element of " + std::to_string(size) + " bytes runs past the end");
    std::string_view data(reinterpret_cast<const char*>(p + at), size);
    at += size;
    if (pad) at = std::min(n, (at + 7) / 8 * 8);
    return {first, data};
  }
};

double Number(uint32_t type, const char* p, size_t i) {
  switch (type) {
    case miINT8:
      return reinterpret_cast<const int8_t*>(p)[i];
    case miUINT8:
      return reinterpret_cast<const uint8_t*>(p)[i];
    case miINT16: {
      int16_t v;
      std::memcpy(&v, p + 2 * i, 2);
      return v;
    }
    case miUINT16: {
      uint16_t v;
      std::memcpy(&v, p + 2 * i, 2);
      return v;
    }
    case miINT32: {
      int32_t v;
      std::memcpy(&v, p + 4 * i, 4);
      return v;
    }
    case miUINT32: {
      uint32_t v;
      std::memcpy(&v, p + 4 * i, 4);
      return v;
    }
    case miSINGLE: {
      float v;
      std::memcpy(&v, p + 4 * i, 4);
      return v;
    }
    case miDOUBLE: {
      double v;
      std::memcpy(&v, p + 8 * i, 8);
      return v;
    }
    case miINT64: {
      int64_t v;
      std::memcpy(&v, p + 8 * i, 8);
      return static_cast<double>(v);
    }
    case miUINT64: {
      uint64_t v;
      std::memcpy(&v, p + 8 * i, 8);
      return static_cast<double>(v);
    }
  }
  return 0;
}

size_t TypeSize(uint32_t type) {
  switch (type) {
    case miINT8:
    case miUINT8:
      return 1;
    case miINT16:
    case miUINT16:
      return 2;
    case miINT32:
    case miUINT32:
    case miSINGLE:
      return 4;
    case miDOUBLE:
    case miINT64:
    case miUINT64:
      return 8;
  }
  return 0;
}

void ReadMatrix(std::string_view body, const std::string& where, MatFile* out) {
  Reader r{where, reinterpret_cast<const uint8_t*>(body.data()), body.size()};
  const auto [flags_type, flags] = r.Element();
  if (flags_type != miUINT32 || flags.size() < 4) r.Fail("array without its flags");
  uint32_t flag_word;
  std::memcpy(&flag_word, flags.data(), 4);
  const uint32_t cls = flag_word & 0xff;
  const bool complex = flag_word & 0x800;
  const auto [dims_type, dims_data] = r.Element();
  if (dims_type != miINT32 || dims_data.size() < 8 || dims_data.size() % 4) r.Fail("array without its dimensions");
  const auto [name_type, name_data] = r.Element();
  if (name_type != miINT8) r.Fail("array without its name");
  const std::string name(name_data);
  if (cls < mxDOUBLE || cls > mxUINT64 || complex) {
    out->skipped.push_back(name);
    return;
  }
  MatArray a;
  size_t count = 1;
  for (size_t i = 0; i < dims_data.size() / 4; ++i) {
    int32_t d;
    std::memcpy(&d, dims_data.data() + 4 * i, 4);
    if (d < 0 || d > (1 << 28)) r.Fail("variable " + name + ": dimension " + std::to_string(d));
    a.dims.push_back(d);
    count *= static_cast<size_t>(d);
    if (count > kMaxInflated) r.Fail("variable " + name + ": too many elements");
  }
  const auto [type, data] = r.Element();
  const size_t size = TypeSize(type);
  if (!size) r.Fail("variable " + name + ": unknown data type " + std::to_string(type));
  if (data.size() != count * size)
    r.Fail("variable " + name + ": " + std::to_string(data.size()) + " bytes of data for " + std::to_string(count) +
           " elements");
  a.values.resize(count);
  for (size_t i = 0; i < count; ++i) a.values[i] = Number(type, data.data(), i);
  out->arrays[name] = std::move(a);
}

std::string Inflate(std::string_view in, const std::string& where) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) throw InputError(where + ": zlib could not start");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  std::string out;
  char buf[1 << 15];
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      inflateEnd(&z);
      throw InputError(where + ": a compressed variable does not decompress (zlib error " + std::to_string(rc) + ")");
    }
    out.append(buf, sizeof buf - z.avail_out);
    if (out.size() > kMaxInflated) {
      inflateEnd(&z);
      throw InputError(where + ": a compressed variable inflates beyond 1 GB");
    }
    if (rc == Z_OK && z.avail_in == 0 && z.avail_out != 0) {
      inflateEnd(&z);
      throw InputError(where + ": a compressed variable is cut short");
    }
  }
  inflateEnd(&z);
  return out;
}

}  // namespace

double MatArray::At(int i, int j, int k) const {
  const int d0 = dims.at(0), d1 = dims.at(1), d2 = dims.size() > 2 ? dims[2] : 1;
  if (i < 0 || j < 0 || k < 0 || i >= d0 || j >= d1 || k >= d2) throw std::out_of_range("MatArray::At");
  return values.at(static_cast<size_t>(i) + static_cast<size_t>(d0) * (j + static_cast<size_t>(d1) * k));
}

const MatArray& MatFile::Get(const std::string& name) const {
  const auto it = arrays.find(name);
  if (it == arrays.end()) throw InputError(path + ": no numeric variable \"" + name + "\"");
  return it->second;
}

MatFile ReadMatFile(const std::filesystem::path& path) { return MatFileFromBytes(ReadTextFile(path), path.string()); }

MatFile MatFileFromBytes(const std::string& bytes, const std::string& where) {
  if (bytes.size() < 128 || bytes.compare(0, 6, "MATLAB") != 0)
    throw InputError(where + ": not a level-5 MAT file (no \"MATLAB\" header)");
  if (bytes[126] != 'I' || bytes[127] != 'M') throw InputError(where + ": big-endian MAT files are not read");
  MatFile out;
  out.path = where;
  Reader r{where, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), 128};
  while (r.at + 8 <= r.n) {
    // Compressed elements are not padded; matrices are.
    const uint32_t peek = [&] {
      uint32_t v;
      std::memcpy(&v, r.p + r.at, 4);
      return v;
    }();
    const auto [type, data] = r.Element(peek != miCOMPRESSED);
    if (type == miCOMPRESSED) {
      const std::string inner = Inflate(data, where);
      Reader ir{where, reinterpret_cast<const uint8_t*>(inner.data()), inner.size()};
      const auto [itype, idata] = ir.Element();
      if (itype != miMATRIX) ir.Fail("compressed element holds type " + std::to_string(itype) + ", not an array");
      ReadMatrix(idata, where, &out);
    } else if (type == miMATRIX) {
      ReadMatrix(data, where, &out);
    }  // other top-level elements carry no variable
  }
  return out;
}

}  // namespace grasp
