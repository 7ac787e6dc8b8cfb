/// @file ply_reader.cpp
/// The PLY point reader (io.h): the header, then the vertex element in
/// ASCII or binary of either byte order; other elements, properties and
/// list properties are skipped. Binary data is read in windows of the
/// file, with a fast path for list-free vertices of float or double.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "featline/io.h"
#include "io/point_sink.h"
#include "io/readers.h"
#include "io/text.h"

namespace featline::io {
namespace {

enum class PlyType : std::uint8_t { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };
enum class PlyEncoding : std::uint8_t { Ascii, BinaryLittleEndian, BinaryBigEndian };

bool parse_ply_type(std::string_view s, PlyType& t) {
  struct Name {
    std::string_view name;
    PlyType type;
  };
  static constexpr Name kNames[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::Uint8},
      {"uint8", PlyType::Uint8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::Uint16},  {"uint16", PlyType::Uint16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::Uint32},     {"uint32", PlyType::Uint32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const Name& n : kNames) {
    if (n.name == s) {
      t = n.type;
      return true;
    }
  }
  return false;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::Uint8:
      return 1;
    case PlyType::Int16:
    case PlyType::Uint16:
      return 2;
    case PlyType::Int32:
    case PlyType::Uint32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  ///< scalar type, or the item type of a list
  bool is_list = false;
  PlyType count_type = PlyType::Uint8;  ///< lists only
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<PlyElement> elements;
};

template <class T, bool Swap>
inline T load(const char* p) {
  T v;
  if constexpr (Swap) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, p, sizeof(T));
    std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof(T));
  } else {
    std::memcpy(&v, p, sizeof(T));
  }
  return v;
}

template <bool Swap>
double load_as_double(const char* p, PlyType t) {
  switch (t) {
    case PlyType::Int8:
      return load<std::int8_t, Swap>(p);
    case PlyType::Uint8:
      return load<std::uint8_t, Swap>(p);
    case PlyType::Int16:
      return load<std::int16_t, Swap>(p);
    case PlyType::Uint16:
      return load<std::uint16_t, Swap>(p);
    case PlyType::Int32:
      return load<std::int32_t, Swap>(p);
    case PlyType::Uint32:
      return load<std::uint32_t, Swap>(p);
    case PlyType::Float32:
      return static_cast<double>(load<float, Swap>(p));
    case PlyType::Float64:
      return load<double, Swap>(p);
  }
  return 0.0;
}

bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

/// Parses the header; on return `lines` stands after `end_header`.
PlyHeader parse_ply_header(const std::string& path, InputFile& lines) {
  PlyHeader h;
  std::string_view line;
  if (!lines.next_line(line) || trim(line) != "ply") {
    fail_line(path, 1, "not a PLY file: the first line is " + quote(line) + ", expected 'ply'");
  }
  std::vector<std::string_view> tok;
  bool have_format = false;
  while (lines.next_line(line)) {
    split(line, tok);
    if (tok.empty()) continue;
    const std::string_view kw = tok[0];
    const std::size_t at = lines.line();
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "format") {
      const bool ok = !have_format && tok.size() == 3 && tok[2].substr(0, 1) == "1";
      if (ok && tok[1] == "ascii") {
        h.encoding = PlyEncoding::Ascii;
      } else if (ok && tok[1] == "binary_little_endian") {
        h.encoding = PlyEncoding::BinaryLittleEndian;
      } else if (ok && tok[1] == "binary_big_endian") {
        h.encoding = PlyEncoding::BinaryBigEndian;
      } else {
        fail_line(path, at,
                  "bad format line " + quote(trim(line)) +
                      " (expected 'format ascii|binary_little_endian|binary_big_endian 1.0')");
      }
      have_format = true;
      continue;
    }
    if (!have_format) fail_line(path, at, "missing format line before " + quote(kw));
    if (kw == "element") {
      PlyElement e;
      if (tok.size() != 3 || !parse_count(tok[2], e.count)) {
        fail_line(path, at, "bad element line " + quote(trim(line)) + " (expected 'element <name> <count>')");
      }
      e.name = std::string(tok[1]);
      h.elements.push_back(std::move(e));
    } else if (kw == "property") {
      if (h.elements.empty()) fail_line(path, at, "property before any element");
      PlyProperty p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.is_list = true;
        if (!parse_ply_type(tok[2], p.count_type)) fail_line(path, at, "unknown property type " + quote(tok[2]));
        if (p.count_type == PlyType::Float32 || p.count_type == PlyType::Float64) {
          fail_line(path, at, "list count type must be an integer type, found " + quote(tok[2]));
        }
        if (!parse_ply_type(tok[3], p.type)) fail_line(path, at, "unknown property type " + quote(tok[3]));
        p.name = std::string(tok[4]);
      } else if (tok.size() == 3 && tok[1] != "list") {
        if (!parse_ply_type(tok[1], p.type)) fail_line(path, at, "unknown property type " + quote(tok[1]));
        p.name = std::string(tok[2]);
      } else {
        fail_line(path, at,
                  "bad property line " + quote(trim(line)) +
                      " (expected 'property <type> <name>' or 'property list <type> <type> <name>')");
      }
      h.elements.back().props.push_back(std::move(p));
    } else if (kw == "end_header") {
      if (tok.size() != 1) fail_line(path, at, "bad end_header line " + quote(trim(line)));
      return h;
    } else {
      fail_line(path, at, "unknown header keyword " + quote(kw));
    }
  }
  fail_at(path, "header", have_format ? "no end_header line" : "no format line and no end_header line");
}

/// Where the six values of a point sit among the vertex properties.
struct VertexLayout {
  int prop[6] = {-1, -1, -1, -1, -1, -1};  ///< property index of x y z nx ny nz
  bool normals = false;
  std::vector<int> role;  ///< per property: 0..5 or -1
};

VertexLayout vertex_layout(const std::string& path, const PlyElement& e) {
  VertexLayout l;
  auto find = [&](std::string_view name) {
    for (std::size_t j = 0; j < e.props.size(); ++j) {
      if (e.props[j].name == name) return static_cast<int>(j);
    }
    return -1;
  };
  const char* xyz[3] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c) {
    l.prop[c] = find(xyz[c]);
    if (l.prop[c] < 0) fail_at(path, "header", std::string("the vertex element has no property '") + xyz[c] + "'");
    if (e.props[l.prop[c]].is_list) {
      fail_at(path, "header", std::string("vertex property '") + xyz[c] + "' is a list");
    }
  }
  const char* names[2][3] = {{"nx", "ny", "nz"}, {"normal_x", "normal_y", "normal_z"}};
  for (const auto& n : names) {
    int idx[3];
    bool all = true;
    for (int c = 0; c < 3; ++c) {
      idx[c] = find(n[c]);
      all = all && idx[c] >= 0 && !e.props[idx[c]].is_list;
    }
    if (all) {
      std::copy_n(idx, 3, l.prop + 3);
      l.normals = true;
      break;
    }
  }
  l.role.assign(e.props.size(), -1);
  for (int c = 0; c < (l.normals ? 6 : 3); ++c) l.role[l.prop[c]] = c;
  return l;
}

std::string declares(const PlyElement& e) {
  return "the header declares " + std::to_string(e.count) + " " + e.name + " elements";
}

void read_ply_ascii(const std::string& path, const PlyHeader& h, std::size_t vertex_element, const VertexLayout& layout,
                    InputFile& lines, PointSink& sink) {
  std::string_view line;
  auto next_line = [&](const PlyElement& e, std::uint64_t k) {
    while (lines.next_line(line)) {
      if (!trim(line).empty()) return;
    }
    fail_line(path, lines.line() + 1,
              "unexpected end of file at " + e.name + " " + std::to_string(k) + " (" + declares(e) + ")");
  };
  for (std::size_t i = 0; i < vertex_element; ++i) {
    for (std::uint64_t k = 0; k < h.elements[i].count; ++k) next_line(h.elements[i], k);
  }
  const PlyElement& e = h.elements[vertex_element];
  std::vector<std::string_view> tok;
  double v[6] = {0, 0, 0, 0, 0, 0};
  for (std::uint64_t k = 0; k < e.count; ++k) {
    next_line(e, k);
    split(line, tok);
    std::size_t t = 0;
    for (std::size_t j = 0; j < e.props.size(); ++j) {
      if (t >= tok.size()) {
        fail_line(path, lines.line(),
                  "too few values for vertex " + std::to_string(k) + ": found " + std::to_string(tok.size()));
      }
      const PlyProperty& p = e.props[j];
      if (!p.is_list) {
        const int r = layout.role[j];
        if (r >= 0 && !parse_double(tok[t], v[r])) fail_line(path, lines.line(), non_numeric(tok[t]));
        ++t;
        continue;
      }
      std::uint64_t n = 0;
      if (!parse_count(tok[t], n)) fail_line(path, lines.line(), "bad list count " + quote(tok[t]));
      if (n > tok.size() - t - 1) {
        fail_line(path, lines.line(),
                  "too few values for vertex " + std::to_string(k) + ": found " + std::to_string(tok.size()));
      }
      t += 1 + static_cast<std::size_t>(n);
    }
    if (t != tok.size()) {
      fail_line(path, lines.line(),
                "too many values for vertex " + std::to_string(k) + ": expected " + std::to_string(t) + ", found " +
                    std::to_string(tok.size()));
    }
    if (const char* bad = sink.add(v, layout.normals)) fail_line(path, lines.line(), bad);
  }
}

enum class Walk { Ok, Truncated, NegativeCount };

/// Advances p past one binary instance of e, recording where each scalar
/// property starts in at[] when at is not null.
template <bool Swap>
Walk walk_instance(const PlyElement& e, const char*& p, const char* end, const char** at) {
  for (std::size_t j = 0; j < e.props.size(); ++j) {
    const PlyProperty& pr = e.props[j];
    if (!pr.is_list) {
      const std::size_t s = type_size(pr.type);
      if (static_cast<std::size_t>(end - p) < s) return Walk::Truncated;
      if (at != nullptr) at[j] = p;
      p += s;
      continue;
    }
    const std::size_t cs = type_size(pr.count_type);
    if (static_cast<std::size_t>(end - p) < cs) return Walk::Truncated;
    const double count = load_as_double<Swap>(p, pr.count_type);
    p += cs;
    if (count < 0) return Walk::NegativeCount;
    const auto bytes = static_cast<std::uint64_t>(count) * type_size(pr.type);
    if (static_cast<std::uint64_t>(end - p) < bytes) return Walk::Truncated;
    p += bytes;
  }
  return Walk::Ok;
}

[[noreturn]] void fail_walk(const std::string& path, const PlyElement& e, std::uint64_t k, Walk w) {
  fail_at(path, e.name + " " + std::to_string(k),
          w == Walk::NegativeCount ? "negative list count" : "unexpected end of data (" + declares(e) + ")");
}

bool has_lists(const PlyElement& e) {
  return std::any_of(e.props.begin(), e.props.end(), [](const PlyProperty& pr) { return pr.is_list; });
}

std::size_t fixed_stride(const PlyElement& e) {
  std::size_t stride = 0;
  for (const PlyProperty& pr : e.props) stride += type_size(pr.type);
  return stride;
}

/// Buffers instance k of an element with list properties and consumes it;
/// the pointers left in at[] stay valid until the next read from `in`.
template <bool Swap>
void read_instance(const std::string& path, InputFile& in, const PlyElement& e, std::uint64_t k, const char** at) {
  for (;;) {
    const char* p = in.data();
    const Walk w = walk_instance<Swap>(e, p, p + in.available(), at);
    if (w == Walk::Ok) {
      in.consume(static_cast<std::size_t>(p - in.data()));
      return;
    }
    if (w == Walk::NegativeCount || in.eof()) fail_walk(path, e, k, w);
    in.fill(in.available() + 1);
  }
}

/// Vertices [first, first + n) of a list-free vertex element at p, every
/// used value of type T (float or double: the fast path).
template <class T, bool Swap>
void read_fixed(const std::string& path, const char* p, std::uint64_t first, std::uint64_t n, std::size_t stride,
                const std::size_t* off, bool normals, PointSink& sink) {
  double v[6] = {0, 0, 0, 0, 0, 0};
  const int m = normals ? 6 : 3;
  for (std::uint64_t i = 0; i < n; ++i, p += stride) {
    for (int c = 0; c < m; ++c) v[c] = static_cast<double>(load<T, Swap>(p + off[c]));
    if (const char* bad = sink.add(v, normals)) fail_at(path, "vertex " + std::to_string(first + i), bad);
  }
}

/// As read_fixed, for values of mixed or integer types.
template <bool Swap>
void read_fixed_any(const std::string& path, const char* p, std::uint64_t first, std::uint64_t n, std::size_t stride,
                    const std::size_t* off, const PlyType* types, bool normals, PointSink& sink) {
  double v[6] = {0, 0, 0, 0, 0, 0};
  const int m = normals ? 6 : 3;
  for (std::uint64_t i = 0; i < n; ++i, p += stride) {
    for (int c = 0; c < m; ++c) v[c] = load_as_double<Swap>(p + off[c], types[c]);
    if (const char* bad = sink.add(v, normals)) fail_at(path, "vertex " + std::to_string(first + i), bad);
  }
}

template <bool Swap>
PointCloud read_ply_binary(const std::string& path, const PlyHeader& h, std::size_t vertex_element,
                           const VertexLayout& layout, InputFile& in, bool drop_invalid, ReadInfo& info) {
  for (std::size_t i = 0; i < vertex_element; ++i) {
    const PlyElement& e = h.elements[i];
    if (has_lists(e)) {
      for (std::uint64_t k = 0; k < e.count; ++k) read_instance<Swap>(path, in, e, k, nullptr);
      continue;
    }
    const std::size_t stride = fixed_stride(e);
    if (stride == 0) continue;
    const std::uint64_t want = e.count <= UINT64_MAX / stride ? e.count * stride : UINT64_MAX;
    const std::uint64_t got = in.skip(want);
    if (got < want) fail_walk(path, e, got / stride, Walk::Truncated);
  }

  const PlyElement& e = h.elements[vertex_element];
  const int m = layout.normals ? 6 : 3;
  std::size_t off[6] = {0, 0, 0, 0, 0, 0};
  PlyType types[6] = {};
  for (int c = 0; c < m; ++c) types[c] = e.props[layout.prop[c]].type;

  if (!has_lists(e)) {
    std::vector<std::size_t> offsets(e.props.size());
    std::size_t stride = 0;
    for (std::size_t j = 0; j < e.props.size(); ++j) {
      offsets[j] = stride;
      stride += type_size(e.props[j].type);
    }
    for (int c = 0; c < m; ++c) off[c] = offsets[layout.prop[c]];
    const bool all_float = std::all_of(types, types + m, [](PlyType t) { return t == PlyType::Float32; });
    const bool all_double = std::all_of(types, types + m, [](PlyType t) { return t == PlyType::Float64; });
    PointSink sink(drop_invalid, bounded(e.count, in.size_hint(), stride));
    for (std::uint64_t i = 0; i < e.count;) {
      if (in.available() < stride && in.fill(stride) < stride) fail_walk(path, e, i, Walk::Truncated);
      const std::uint64_t n = std::min<std::uint64_t>(e.count - i, in.available() / stride);
      if (all_float) {
        read_fixed<float, Swap>(path, in.data(), i, n, stride, off, layout.normals, sink);
      } else if (all_double) {
        read_fixed<double, Swap>(path, in.data(), i, n, stride, off, layout.normals, sink);
      } else {
        read_fixed_any<Swap>(path, in.data(), i, n, stride, off, types, layout.normals, sink);
      }
      in.consume(static_cast<std::size_t>(n * stride));
      i += n;
    }
    return sink.finish(info);
  }

  std::size_t min_size = 0;
  for (const PlyProperty& pr : e.props) min_size += type_size(pr.is_list ? pr.count_type : pr.type);
  PointSink sink(drop_invalid, bounded(e.count, in.size_hint(), min_size));
  std::vector<const char*> at(e.props.size(), nullptr);
  double v[6] = {0, 0, 0, 0, 0, 0};
  for (std::uint64_t i = 0; i < e.count; ++i) {
    read_instance<Swap>(path, in, e, i, at.data());
    for (int c = 0; c < m; ++c) v[c] = load_as_double<Swap>(at[layout.prop[c]], types[c]);
    if (const char* bad = sink.add(v, layout.normals)) fail_at(path, "vertex " + std::to_string(i), bad);
  }
  return sink.finish(info);
}

}  // namespace

PointCloud read_ply(const std::string& path, InputFile& in, const ReadOptions& opt, ReadInfo& info) {
  const PlyHeader h = parse_ply_header(path, in);

  std::size_t vertex_element = h.elements.size();
  for (std::size_t i = 0; i < h.elements.size(); ++i) {
    if (h.elements[i].name == "vertex") {
      vertex_element = i;
      break;
    }
  }
  if (vertex_element == h.elements.size()) fail_at(path, "header", "no vertex element");
  const VertexLayout layout = vertex_layout(path, h.elements[vertex_element]);
  for (std::size_t i = 0; i < h.elements.size(); ++i) {
    if (i != vertex_element) info.ignored_elements += static_cast<std::size_t>(h.elements[i].count);
  }

  if (h.encoding == PlyEncoding::Ascii) {
    PointSink sink(opt.drop_invalid, bounded(h.elements[vertex_element].count, in.size_hint(), 6));
    read_ply_ascii(path, h, vertex_element, layout, in, sink);
    return sink.finish(info);
  }
  const bool swap = (h.encoding == PlyEncoding::BinaryLittleEndian) != host_is_little_endian();
  return swap ? read_ply_binary<true>(path, h, vertex_element, layout, in, opt.drop_invalid, info)
              : read_ply_binary<false>(path, h, vertex_element, layout, in, opt.drop_invalid, info);
}

}  // namespace featline::io
