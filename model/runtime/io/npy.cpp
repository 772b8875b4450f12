#include "model/runtime/io/npy.hpp"

#include <zip.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <memory>
#include <string_view>

#include "model/base/error.hpp"
#include "model/base/tensor_limits.hpp"

namespace grconv {
namespace {

struct DtypeName {
  NpyDtype dtype;
  const char* descr;
};
constexpr DtypeName kDtypes[] = {{NpyDtype::f32, "<f4"}, {NpyDtype::f64, "<f8"},    {NpyDtype::u8, "|u1"},
                                 {NpyDtype::i8, "|i1"},  {NpyDtype::i32, "<i4"},    {NpyDtype::i64, "<i8"},
                                 {NpyDtype::u16, "<u2"}, {NpyDtype::boolean, "|b1"}};

const char* descr_of(NpyDtype dtype) {
  for (const auto& d : kDtypes)
    if (d.dtype == dtype) return d.descr;
  return "?";
}

std::vector<uint8_t> read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + path + "'");
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  Shape shape;
};

// The header is a Python dict literal, e.g. {'descr': '<f4', 'fortran_order': False, 'shape': (3, 224, 224), }.
// Parsed by a loop over its characters (no recursion, no regex: libstdc++'s regex matcher recurses per
// character and a long header overflows the stack), accepting exactly the three keys numpy writes.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& what) : s_(text), what_(what) {}

  NpyHeader parse() {
    NpyHeader h;
    bool seen_descr = false, seen_fortran = false, seen_shape = false;
    expect('{');
    for (;;) {
      skip_space();
      if (peek() == '}') break;
      const std::string key = string_literal();
      expect(':');
      bool* seen = nullptr;
      if (key == "descr") {
        seen = &seen_descr;
        h.descr = string_literal();
      } else if (key == "fortran_order") {
        seen = &seen_fortran;
        h.fortran_order = boolean();
      } else if (key == "shape") {
        seen = &seen_shape;
        h.shape = tuple_of_ints();
      } else {
        fail("unexpected key '" + printable(key) + "'");
      }
      if (*seen) fail("key '" + key + "' given twice");
      *seen = true;
      skip_space();
      if (peek() == ',') ++pos_;
      else if (peek() != '}') fail("expected ',' or '}'");
    }
    ++pos_;  // '}'
    for (; pos_ < s_.size(); ++pos_)
      if (s_[pos_] != ' ' && s_[pos_] != '\n' && s_[pos_] != '\0') fail("unexpected text after the dict");
    if (!seen_descr) throw Error(what_ + ": .npy header has no descr");
    if (!seen_fortran) throw Error(what_ + ": .npy header has no fortran_order");
    if (!seen_shape) throw Error(what_ + ": .npy header has no shape");
    return h;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw Error(what_ + ": bad .npy header at byte " + std::to_string(pos_) + ": " + why);
  }
  static std::string printable(std::string s) {
    if (s.size() > 32) s.resize(32);
    for (char& c : s)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
    return s;
  }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void skip_space() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n')) ++pos_;
  }
  void expect(char c) {
    skip_space();
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string string_literal() {
    skip_space();
    const char quote = peek();
    if (quote != '\'' && quote != '"') fail("expected a quoted string");
    const size_t start = ++pos_;
    while (pos_ < s_.size() && s_[pos_] != quote) ++pos_;
    if (pos_ >= s_.size()) fail("unterminated string");
    return std::string(s_.substr(start, pos_++ - start));
  }
  bool boolean() {
    skip_space();
    for (const std::string_view word : {std::string_view("True"), std::string_view("False")}) {
      if (s_.substr(pos_, word.size()) == word) {
        pos_ += word.size();
        return word == "True";
      }
    }
    fail("expected True or False");
  }
  // (), (n,), (a, b, c) with an optional trailing comma; Python 2's long suffix (3L) is accepted.
  Shape tuple_of_ints() {
    Shape shape;
    expect('(');
    for (;;) {
      skip_space();
      if (peek() == ')') break;
      if (peek() == '-') fail("negative .npy dimension");
      if (peek() < '0' || peek() > '9') fail("expected a dimension");
      int64_t d = 0;
      const size_t start = pos_;
      while (peek() >= '0' && peek() <= '9') {
        // Beyond 2^40 per dimension is absurd for any array this project reads; stop before int64 overflows.
        if (d > (int64_t(1) << 40)) fail("absurd .npy dimension " + printable(std::string(s_.substr(start, 24))));
        d = d * 10 + (peek() - '0');
        ++pos_;
      }
      if (d > (int64_t(1) << 40)) fail("absurd .npy dimension " + std::to_string(d));
      if (peek() == 'L') ++pos_;
      if (shape.size() >= 32) fail("more than 32 dimensions");  // numpy's limit
      shape.push_back(d);
      skip_space();
      if (peek() == ',') ++pos_;
      else if (peek() != ')') fail("expected ',' or ')' in the shape");
    }
    ++pos_;  // ')'
    return shape;
  }

  std::string_view s_;
  size_t pos_ = 0;
  const std::string& what_;
};

NpyHeader parse_header(std::string_view text, const std::string& what) { return HeaderParser(text, what).parse(); }

}  // namespace

size_t npy_item_size(NpyDtype dtype) {
  switch (dtype) {
    case NpyDtype::f32:
    case NpyDtype::i32: return 4;
    case NpyDtype::f64:
    case NpyDtype::i64: return 8;
    case NpyDtype::u16: return 2;
    default: return 1;
  }
}

size_t NpyArray::item_size() const { return npy_item_size(dtype); }

Tensor NpyArray::to_float() const {
  Tensor t(shape);
  const size_t n = t.data.size();
  auto convert = [&](auto tag) {
    using T = decltype(tag);
    for (size_t i = 0; i < n; ++i) {
      T v;
      std::memcpy(&v, bytes.data() + i * sizeof(T), sizeof(T));
      t.data[i] = float(v);
    }
  };
  switch (dtype) {
    case NpyDtype::f32:
      if (n) std::memcpy(t.data.data(), bytes.data(), n * 4);  // an empty array has no buffer to copy into
      break;
    case NpyDtype::f64: convert(double{}); break;
    case NpyDtype::u8:
    case NpyDtype::boolean: convert(uint8_t{}); break;
    case NpyDtype::i8: convert(int8_t{}); break;
    case NpyDtype::i32: convert(int32_t{}); break;
    case NpyDtype::i64: convert(int64_t{}); break;
    case NpyDtype::u16: convert(uint16_t{}); break;
  }
  return t;
}

namespace {

// What the preamble and header say: the array without its data, where the data starts and how long it is.
struct NpyLayout {
  NpyArray array;
  size_t offset = 0, nbytes = 0;
};

NpyLayout describe_npy(std::span<const uint8_t> data, const std::string& what) {
  static const uint8_t kMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (data.size() < 10 || std::memcmp(data.data(), kMagic, 6) != 0) throw Error(what + ": not a .npy file (bad magic)");
  const int major = data[6];
  size_t header_len = 0, preamble = 0;
  if (major == 1) {
    header_len = size_t(data[8]) | (size_t(data[9]) << 8);
    preamble = 10;
  } else if (major == 2 || major == 3) {
    if (data.size() < 12) throw Error(what + ": truncated .npy header");
    header_len = size_t(data[8]) | (size_t(data[9]) << 8) | (size_t(data[10]) << 16) | (size_t(data[11]) << 24);
    preamble = 12;
  } else {
    throw Error(what + ": unsupported .npy version " + std::to_string(major));
  }
  if (header_len > kMaxNpyHeaderBytes)
    throw Error(what + ": .npy header of " + std::to_string(header_len) + " bytes (numpy writes at most " +
                std::to_string(kMaxNpyHeaderBytes) + ")");
  if (preamble + header_len > data.size()) throw Error(what + ": truncated .npy header");
  const std::string_view header(reinterpret_cast<const char*>(data.data() + preamble), header_len);
  const NpyHeader h = parse_header(header, what);
  NpyArray array;
  bool known = false;
  for (const auto& d : kDtypes) {
    std::string alt = d.descr;
    if (alt[0] == '|') alt[0] = '<';
    if (h.descr == d.descr || h.descr == alt) {
      array.dtype = d.dtype;
      known = true;
    }
  }
  if (!known) throw Error(what + ": unsupported dtype '" + h.descr + "' (big-endian or non-numeric)");
  if (h.fortran_order) throw Error(what + ": Fortran-order arrays are not supported");
  array.shape = h.shape;
  const std::string dims = shape_to_string(array.shape);
  const size_t offset = preamble + header_len;
  // The element count, checked per factor so that no product of the dimensions overflows (Tensor and
  // shape_numel multiply them all, in order, even when one is 0); the size check below then reports a
  // shape the data does not fill.
  const size_t limit = (size_t(1) << 62) / array.item_size();
  size_t numel = 1;
  bool empty = false;
  for (const int64_t d : array.shape) {
    if (d == 0) {
      empty = true;
      continue;
    }
    if (numel > limit / size_t(d)) throw Error(what + ": absurd .npy shape " + dims);
    numel *= size_t(d);
  }
  if (!empty && numel > uint64_t(kMaxTensorElements))
    throw Error(what + ": .npy shape " + dims + " has " + std::to_string(numel) + " elements, more than any " +
                "supported GR-ConvNet3 tensor or camera frame needs (" + std::to_string(kMaxTensorElements) + ")");
  const size_t nbytes = (empty ? 0 : numel) * array.item_size();
  return {std::move(array), offset, nbytes};
}

}  // namespace

NpyArray parse_npy(std::span<const uint8_t> data, const std::string& what) {
  NpyLayout l = describe_npy(data, what);
  if (data.size() - l.offset < l.nbytes)
    throw Error(what + ": truncated .npy data (" + std::to_string(data.size() - l.offset) + " of " +
                std::to_string(l.nbytes) + " bytes)");
  l.array.bytes.assign(data.begin() + long(l.offset), data.begin() + long(l.offset + l.nbytes));
  return std::move(l.array);
}

std::vector<uint8_t> serialize_npy(const NpyArray& array) {
  std::string header = "{'descr': '" + std::string(descr_of(array.dtype)) + "', 'fortran_order': False, 'shape': (";
  for (size_t i = 0; i < array.shape.size(); ++i) {
    if (i) header += ", ";
    header += std::to_string(array.shape[i]);
  }
  if (array.shape.size() == 1) header += ",";  // Python's one-element tuple
  header += "), }";
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::vector<uint8_t> out = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
  out.push_back(uint8_t(header.size() & 0xff));
  out.push_back(uint8_t(header.size() >> 8));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), array.bytes.begin(), array.bytes.end());
  return out;
}

NpyArray make_npy(const Tensor& tensor) {
  NpyArray a;
  a.dtype = NpyDtype::f32;
  a.shape = tensor.shape;
  a.bytes.resize(tensor.data.size() * 4);
  std::memcpy(a.bytes.data(), tensor.data.data(), a.bytes.size());
  return a;
}

NpyArray read_npy(const std::string& path) {
  const auto bytes = read_file_bytes(path);
  return parse_npy(bytes, path);
}

Tensor read_npy_float(const std::string& path) { return read_npy(path).to_float(); }

void write_npy(const std::string& path, const NpyArray& array) {
  const auto bytes = serialize_npy(array);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error("cannot write '" + path + "'");
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!out) throw Error("write failed for '" + path + "'");
}

void write_npy(const std::string& path, const Tensor& tensor) { write_npy(path, make_npy(tensor)); }

std::map<std::string, NpyArray> read_npz(const std::string& path) {
  int err = 0;
  std::unique_ptr<zip_t, decltype(&zip_close)> archive(zip_open(path.c_str(), ZIP_RDONLY, &err), &zip_close);
  if (!archive) throw Error("cannot open '" + path + "' as .npz (zip error " + std::to_string(err) + ")");
  std::map<std::string, NpyArray> out;
  const zip_int64_t n = zip_get_num_entries(archive.get(), 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    zip_stat_t st;
    if (zip_stat_index(archive.get(), zip_uint64_t(i), 0, &st) != 0) throw Error(path + ": unreadable zip entry");
    std::string name = st.name;
    // What a member may inflate to: the largest .npy a supported GR-ConvNet3 can need (a bomb is refused before
    // one byte is inflated); below that, the member's own header says exactly how long it must be.
    constexpr zip_uint64_t kMaxMember = 12 + kMaxNpyHeaderBytes + kMaxTensorBytes;
    if (st.size > kMaxMember)
      throw Error(path + ": member '" + name + "' inflates to " + std::to_string(st.size) + " bytes, more than the " +
                  std::to_string(kMaxMember) + " of the largest array a supported GR-ConvNet3 needs");
    std::unique_ptr<zip_file_t, decltype(&zip_fclose)> file(zip_fopen_index(archive.get(), zip_uint64_t(i), 0),
                                                            &zip_fclose);
    if (!file) throw Error(path + ": cannot read member '" + name + "'");
    // st.size is only what the archive claims (a few hostile bytes can claim gigabytes): memory grows with the
    // data actually read, in chunks.
    std::vector<uint8_t> bytes, chunk(size_t(1) << 16);
    bytes.reserve(size_t(std::min<zip_uint64_t>(st.size, zip_uint64_t(1) << 24)));
    bool sized = false;
    for (;;) {
      const zip_int64_t got = zip_fread(file.get(), chunk.data(), chunk.size());
      if (got < 0) throw Error(path + ": cannot read member '" + name + "'");
      if (got == 0) break;
      if (bytes.size() + size_t(got) > st.size)
        throw Error(path + ": member '" + name + "' longer than its header says");
      bytes.insert(bytes.end(), chunk.begin(), chunk.begin() + got);
      if (!sized && bytes.size() >= std::min<zip_uint64_t>(st.size, 12 + kMaxNpyHeaderBytes)) {
        sized = true;
        const NpyLayout l = describe_npy(bytes, path + ":" + name);
        if (st.size > l.offset + l.nbytes)
          throw Error(path + ": member '" + name + "' inflates to " + std::to_string(st.size) +
                      " bytes, but its .npy header describes " + std::to_string(l.offset + l.nbytes));
      }
    }
    if (bytes.size() != st.size) throw Error(path + ": truncated member '" + name + "'");
    if (name.size() > 4 && name.ends_with(".npy")) name.resize(name.size() - 4);
    out[name] = parse_npy(bytes, path + ":" + name);
  }
  return out;
}

void write_npz(const std::string& path, const std::map<std::string, Tensor>& arrays) {
  int err = 0;
  std::unique_ptr<zip_t, decltype(&zip_discard)> archive(zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err),
                                                         &zip_discard);
  if (!archive) throw Error("cannot create '" + path + "'");
  std::vector<std::vector<uint8_t>> keep;  // libzip reads the buffers at close time
  keep.reserve(arrays.size());
  for (const auto& [name, tensor] : arrays) {
    keep.push_back(serialize_npy(make_npy(tensor)));
    zip_source_t* src = zip_source_buffer(archive.get(), keep.back().data(), keep.back().size(), 0);
    if (!src || zip_file_add(archive.get(), (name + ".npy").c_str(), src, ZIP_FL_OVERWRITE) < 0) {
      if (src) zip_source_free(src);
      throw Error(path + ": cannot add '" + name + "'");
    }
  }
  zip_t* raw = archive.release();
  if (zip_close(raw) != 0) {
    zip_discard(raw);
    throw Error("cannot finish writing '" + path + "'");
  }
}

}  // namespace grconv
