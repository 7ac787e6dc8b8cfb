/// @file io.cpp
/// Point cloud readers, the OpenMesh-backed mesh reader, the output writers
/// and atomic file output (see io.h). The readers stream a file through one
/// reusable buffer (so the memory they touch is little more than the cloud
/// they return) and parse numbers with std::from_chars, independent of the
/// C locale. The writers build the whole file in memory and write it once.

#include "featline/io.h"

#include "geometry/triangles.h"

// OpenMesh's VectorT default constructor leaves its components uninitialized
// on purpose; GCC 12 then flags the property containers' push_back(T()).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <unistd.h>  // getpid

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <tuple>
#include <vector>

namespace featline {
namespace {

// ---------------------------------------------------------------------------
// Errors

[[noreturn]] void fail_line(const std::string& path, std::size_t line, const std::string& what) {
  throw IoError(path + ":" + std::to_string(line) + ": " + what);
}

[[noreturn]] void fail_at(const std::string& path, const std::string& where, const std::string& what) {
  throw IoError(path + ": " + where + ": " + what);
}

std::string errno_text(int err) { return err != 0 ? std::strerror(err) : "unknown error"; }

/// A token or line for an error message: quoted, at most 40 characters,
/// control characters replaced so that the message stays on one line.
std::string quote(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string q = "'";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    q += (c < 0x20 || c == 0x7f) ? '?' : s[i];
  }
  if (s.size() > kMax) q += "...";
  q += '\'';
  return q;
}

/// ASCII lower case (std::tolower depends on the locale).
std::string lower(std::string s) {
  for (char& c : s) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return s;
}

/// Lower-case extension with its dot (".ply"), or "" when there is none.
std::string extension_of(const std::string& path) { return lower(std::filesystem::path(path).extension().string()); }

// ---------------------------------------------------------------------------
// Buffered input

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Sequential reader of a file through one reusable buffer, as text lines
/// (counted, 1-based) or as binary windows. Reading in chunks keeps the
/// memory touched by a reader close to the size of its result.
class InputFile {
 public:
  explicit InputFile(const std::string& path) : path_(path) {
    errno = 0;
    file_.reset(std::fopen(path.c_str(), "rb"));
    if (file_ == nullptr) throw IoError(path + ": cannot open: " + errno_text(errno));
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": cannot open: " + errno_text(EISDIR));
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    size_hint_ = ec ? 0 : static_cast<std::size_t>(size);
    refill();
  }
  /// Size of the file when it was opened (0 when unknown).
  std::size_t size_hint() const { return size_hint_; }
  /// True when the file holds nothing but whitespace (checked on the first chunk).
  bool blank() const {
    return eof_ && std::all_of(buf_.get() + begin_, buf_.get() + end_, [](char c) { return is_blank(c) || c == '\n'; });
  }

  /// Next line without '\n' and a trailing '\r'; false at the end of the
  /// file. The view is valid until the next call of any member.
  bool next_line(std::string_view& line) {
    std::size_t scanned = 0;
    for (;;) {
      const char* b = buf_.get() + begin_;
      const std::size_t avail = end_ - begin_;
      const auto* nl = static_cast<const char*>(std::memchr(b + scanned, '\n', avail - scanned));
      if (nl != nullptr || (eof_ && avail > 0)) {
        const char* e = nl != nullptr ? nl : b + avail;
        line = std::string_view(b, static_cast<std::size_t>(e - b));
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        begin_ = nl != nullptr ? static_cast<std::size_t>(nl + 1 - buf_.get()) : end_;
        ++line_;
        return true;
      }
      if (eof_) return false;
      scanned = avail;
      refill();
    }
  }
  /// Number of the line last returned by next_line() (0 before the first).
  std::size_t line() const { return line_; }

  /// Buffered bytes at the read position.
  const char* data() const { return buf_.get() + begin_; }
  std::size_t available() const { return end_ - begin_; }
  bool eof() const { return eof_; }
  /// Buffers at least n bytes unless the file ends first; returns available().
  std::size_t fill(std::size_t n) {
    while (available() < n && !eof_) refill();
    return available();
  }
  /// Drops n buffered bytes (n <= available()).
  void consume(std::size_t n) { begin_ += n; }
  /// Skips up to n bytes; returns how many were skipped (< n at the end of the file).
  std::uint64_t skip(std::uint64_t n) {
    std::uint64_t done = 0;
    while (done < n) {
      if (available() == 0 && fill(1) == 0) break;
      const auto k = static_cast<std::size_t>(std::min<std::uint64_t>(n - done, available()));
      consume(k);
      done += k;
    }
    return done;
  }

 private:
  static constexpr std::size_t kChunk = std::size_t{1} << 20;
  static constexpr std::size_t kMinChunk = std::size_t{1} << 12;

  /// Moves the unread bytes to the front (growing the buffer when they fill
  /// it) and reads what fits.
  void refill() {
    if (begin_ > 0) {
      std::memmove(buf_.get(), buf_.get() + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    if (end_ == cap_) {
      // The first buffer takes a small file whole (one byte more, so that
      // its end is seen at once) instead of a full chunk.
      const std::size_t first = size_hint_ > 0 ? std::clamp(size_hint_ + 1, kMinChunk, kChunk) : kChunk;
      const std::size_t cap = cap_ == 0 ? first : std::max(kChunk, 2 * cap_);
      std::unique_ptr<char[]> bigger(new char[cap]);
      if (end_ > 0) std::memcpy(bigger.get(), buf_.get(), end_);
      buf_ = std::move(bigger);
      cap_ = cap;
    }
    const std::size_t want = cap_ - end_;
    const std::size_t got = std::fread(buf_.get() + end_, 1, want, file_.get());
    end_ += got;
    if (got < want) {
      if (std::ferror(file_.get())) throw IoError(path_ + ": cannot read: " + errno_text(errno));
      eof_ = true;
    }
  }

  std::string path_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_{nullptr, &std::fclose};
  std::size_t size_hint_ = 0;
  std::unique_ptr<char[]> buf_;
  std::size_t cap_ = 0, begin_ = 0, end_ = 0;
  bool eof_ = false;
  std::size_t line_ = 0;
};

std::string_view strip_comment(std::string_view line) {
  const std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

/// Whitespace-separated tokens of a line.
void split(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  const char* p = line.data();
  const char* end = p + line.size();
  while (p < end) {
    while (p < end && is_blank(*p)) ++p;
    if (p == end) break;
    const char* b = p;
    while (p < end && !is_blank(*p)) ++p;
    tokens.emplace_back(b, static_cast<std::size_t>(p - b));
  }
}

/// The value from_chars refused as out of range: +-inf on overflow, +-0 on
/// underflow, judged from the decimal exponent of the leading digit.
double out_of_range_value(const char* b, const char* e) {
  const bool negative = *b == '-';
  if (negative) ++b;
  long long magnitude = 0;  // decimal exponent of the first nonzero digit
  bool seen_digit = false, after_point = false;
  long long int_digits = 0, leading_frac_zeros = 0;
  const char* p = b;
  for (; p < e && *p != 'e' && *p != 'E'; ++p) {
    if (*p == '.') {
      after_point = true;
    } else if (!after_point) {
      if (seen_digit || *p != '0') {
        seen_digit = true;
        ++int_digits;
      }
    } else if (!seen_digit) {
      if (*p == '0') {
        ++leading_frac_zeros;
      } else {
        seen_digit = true;
      }
    }
  }
  magnitude = int_digits > 0 ? int_digits - 1 : -(leading_frac_zeros + 1);
  if (p < e) {
    long long exponent = 0;
    const char* q = p + 1;
    const bool neg_exp = q < e && *q == '-';
    if (q < e && (*q == '-' || *q == '+')) ++q;
    for (; q < e && exponent < 100000; ++q) exponent = 10 * exponent + (*q - '0');
    magnitude += neg_exp ? -exponent : exponent;
  }
  const double v = magnitude > 0 ? HUGE_VAL : 0.0;
  return negative ? -v : v;
}

/// Parses a whole token as a decimal floating-point number (a leading '+'
/// allowed; "nan" and "inf" parse to non-finite values).
bool parse_double(std::string_view tok, double& value) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '+' || *b == '-')) return false;
  }
  if (b == e) return false;
  const auto r = std::from_chars(b, e, value);
  if (r.ptr != e) return false;
  if (r.ec == std::errc::result_out_of_range) {
    value = out_of_range_value(b, e);
    return true;
  }
  return r.ec == std::errc();
}

/// Parses a whole token as a non-negative decimal integer.
bool parse_count(std::string_view tok, std::uint64_t& value) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b == e) return false;
  const auto r = std::from_chars(b, e, value);
  return r.ec == std::errc() && r.ptr == e;
}

std::string non_numeric(std::string_view tok) { return "non-numeric token " + quote(tok); }

// ---------------------------------------------------------------------------
// Point accumulation

/// Rows appended to an N x 3 matrix whose capacity grows geometrically;
/// Eigen reallocates with realloc, so growing and the final shrink are cheap.
class RowBuffer {
 public:
  void reserve(std::size_t rows) {
    if (static_cast<Eigen::Index>(rows) > m_.rows()) m_.conservativeResize(static_cast<Eigen::Index>(rows), 3);
  }
  void push(const double* v) {
    if (n_ == m_.rows()) m_.conservativeResize(std::max<Eigen::Index>(1024, 2 * m_.rows()), 3);
    double* row = m_.data() + 3 * n_;
    row[0] = v[0];
    row[1] = v[1];
    row[2] = v[2];
    ++n_;
  }
  Eigen::Index size() const { return n_; }
  void clear() {
    m_.resize(0, 3);
    n_ = 0;
  }
  /// Keeps the rows i with keep[i], in order.
  void compact(const std::vector<char>& keep) {
    Eigen::Index j = 0;
    for (Eigen::Index i = 0; i < n_; ++i) {
      if (keep[static_cast<std::size_t>(i)]) m_.row(j++) = m_.row(i);
    }
    n_ = j;
  }
  /// The rows pushed, as an n x 3 matrix; the buffer is left empty.
  Points take() {
    if (m_.rows() != n_) m_.conservativeResize(n_, 3);
    Points out = std::move(m_);
    m_.resize(0, 3);
    n_ = 0;
    return out;
  }

 private:
  Points m_ = Points(0, 3);
  Eigen::Index n_ = 0;
};

/// Collects points (and normals) and applies the non-finite policy.
class PointSink {
 public:
  PointSink(bool drop_invalid, std::size_t expected) : drop_(drop_invalid), expected_(expected) {
    xyz_.reserve(expected);
  }

  /// Adds v[0..2] and, when has_normal, the normal v[3..5]. Normals are kept
  /// only when the first point and every later one has them. Returns nullptr
  /// when the point was kept or dropped, else what is wrong with it.
  const char* add(const double* v, bool has_normal) {
    if (!decided_) {
      decided_ = true;
      normals_ = has_normal;
      if (normals_) nrm_.reserve(expected_);
    } else if (normals_ && !has_normal) {
      normals_ = false;
      nrm_.clear();
    }
    const char* bad = nullptr;
    if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))) {
      bad = "non-finite coordinate";
    } else if (has_normal && !(std::isfinite(v[3]) && std::isfinite(v[4]) && std::isfinite(v[5]))) {
      bad = "non-finite normal";
    }
    if (bad != nullptr) {
      if (!drop_) return bad;
      ++dropped_;
      return nullptr;
    }
    xyz_.push(v);
    if (normals_) nrm_.push(v + 3);
    return nullptr;
  }

  PointCloud finish(ReadInfo& info) {
    PointCloud cloud;
    cloud.points = xyz_.take();
    if (normals_ && cloud.points.rows() > 0) {
      cloud.normals = nrm_.take();
    } else {
      cloud.normals.resize(0, 3);
    }
    info.dropped_invalid += dropped_;
    return cloud;
  }

 private:
  bool drop_;
  std::size_t expected_;
  bool decided_ = false;
  bool normals_ = false;
  std::size_t dropped_ = 0;
  RowBuffer xyz_, nrm_;
};

/// A reservation that a lying header cannot blow up: at most one point per
/// `min_bytes` bytes of the file.
std::size_t bounded(std::uint64_t declared, std::size_t bytes, std::size_t min_bytes) {
  return static_cast<std::size_t>(std::min<std::uint64_t>(declared, bytes / min_bytes + 1));
}

// ---------------------------------------------------------------------------
// XYZ / PTS / TXT

PointCloud read_xyz(const std::string& path, InputFile& in, const ReadOptions& opt, ReadInfo& info) {
  PointSink sink(opt.drop_invalid, in.size_hint() / 24);
  std::vector<std::string_view> tok;
  std::string_view line;
  bool content = false;  // any non-blank line, comments included
  bool first = true;
  bool has_count = false;
  std::uint64_t declared = 0, seen = 0;
  double v[6];
  while (in.next_line(line)) {
    if (trim(line).empty()) continue;
    content = true;
    split(strip_comment(line), tok);
    if (tok.empty()) continue;
    if (first) {
      first = false;
      // PTS: a first line holding only the point count.
      if (tok.size() == 1 && parse_count(tok[0], declared)) {
        has_count = true;
        continue;
      }
    }
    if (tok.size() != 3 && tok.size() != 6) {
      fail_line(path, in.line(), "expected 3 or 6 values (x y z [nx ny nz]), found " + std::to_string(tok.size()));
    }
    if (has_count && seen == declared) {
      fail_line(path, in.line(), "more points than the count line declares (" + std::to_string(declared) + ")");
    }
    for (std::size_t i = 0; i < tok.size(); ++i) {
      if (!parse_double(tok[i], v[i])) fail_line(path, in.line(), non_numeric(tok[i]));
    }
    ++seen;
    if (const char* bad = sink.add(v, tok.size() == 6)) fail_line(path, in.line(), bad);
  }
  if (!content) fail_line(path, 1, "empty file");
  if (has_count && seen < declared) {
    fail_line(path, in.line() + 1,
              "unexpected end of file: the count line declares " + std::to_string(declared) + " points, found " +
                  std::to_string(seen));
  }
  return sink.finish(info);
}

// ---------------------------------------------------------------------------
// OFF

/// Next line with tokens, comments removed; false at the end of the file.
bool next_tokens(InputFile& in, std::vector<std::string_view>& tok, std::string_view* raw = nullptr) {
  std::string_view line;
  while (in.next_line(line)) {
    split(strip_comment(line), tok);
    if (!tok.empty()) {
      if (raw != nullptr) *raw = line;
      return true;
    }
  }
  return false;
}

PointCloud read_off(const std::string& path, InputFile& in, const ReadOptions& opt, ReadInfo& info) {
  std::vector<std::string_view> tok;
  std::string_view raw;
  if (!next_tokens(in, tok, &raw)) fail_line(path, 1, "empty file (no OFF header)");

  // [ST][C][N]OFF; the 4 (4D) and n (n-D) variants are not clouds in 3D.
  const std::string keyword(tok[0]);
  std::string_view rest = keyword;
  if (rest.substr(0, 2) == "ST") rest.remove_prefix(2);
  if (!rest.empty() && rest.front() == 'C') rest.remove_prefix(1);
  const bool normals = !rest.empty() && rest.front() == 'N';
  if (normals) rest.remove_prefix(1);
  if (rest == "4OFF" || rest == "nOFF") {
    fail_line(path, in.line(), "unsupported OFF variant " + quote(keyword) + " (only 3D OFF is read)");
  }
  if (rest != "OFF") {
    fail_line(path, in.line(), "not an OFF file: expected an OFF, COFF, NOFF or CNOFF header, found " + quote(keyword));
  }
  if (tok.size() > 1 && tok[1] == "BINARY") fail_line(path, in.line(), "binary OFF is not supported");
  // The counts usually have their own line but may follow the keyword.
  if (tok.size() > 1) {
    tok.erase(tok.begin());
  } else if (!next_tokens(in, tok, &raw)) {
    fail_line(path, in.line() + 1, "unexpected end of file: missing counts line (vertices faces edges)");
  }
  std::uint64_t nums[3] = {0, 0, 0};
  bool ok = tok.size() <= 3;
  for (std::size_t i = 0; ok && i < tok.size(); ++i) ok = parse_count(tok[i], nums[i]);
  if (!ok) {
    fail_line(path, in.line(), "bad counts line " + quote(trim(raw)) + " (expected 'vertices faces edges')");
  }
  const std::uint64_t num_vertices = nums[0], num_faces = nums[1];

  const std::size_t need = normals ? 6 : 3;
  PointSink sink(opt.drop_invalid, bounded(num_vertices, in.size_hint(), 6));
  double v[6];
  for (std::uint64_t k = 0; k < num_vertices; ++k) {
    if (!next_tokens(in, tok)) {
      fail_line(path, in.line() + 1,
                "unexpected end of file: the header declares " + std::to_string(num_vertices) + " vertices, found " +
                    std::to_string(k));
    }
    if (tok.size() < need) {
      fail_line(path, in.line(),
                "too few values for vertex " + std::to_string(k) + ": expected at least " + std::to_string(need) +
                    ", found " + std::to_string(tok.size()));
    }
    for (std::size_t i = 0; i < need; ++i) {
      if (!parse_double(tok[i], v[i])) fail_line(path, in.line(), non_numeric(tok[i]));
    }
    if (const char* bad = sink.add(v, normals)) fail_line(path, in.line(), bad);
  }
  // Faces are ignored, but too few of them means the vertex count was wrong.
  std::uint64_t face_lines = 0;
  while (face_lines < num_faces && next_tokens(in, tok)) ++face_lines;
  if (face_lines < num_faces) {
    fail_line(path, in.line() + 1,
              "unexpected end of file: the header declares " + std::to_string(num_vertices) + " vertices and " +
                  std::to_string(num_faces) + " faces, found " + std::to_string(face_lines) +
                  " face lines after the vertices");
  }
  if (next_tokens(in, tok)) {
    fail_line(path, in.line(),
              "more lines than the header declares (" + std::to_string(num_vertices) + " vertices, " +
                  std::to_string(num_faces) + " faces)");
  }
  info.ignored_elements += static_cast<std::size_t>(num_faces);
  return sink.finish(info);
}

// ---------------------------------------------------------------------------
// OBJ

PointCloud read_obj(const std::string& path, InputFile& in, const ReadOptions& opt, ReadInfo& info) {
  std::vector<std::string_view> tok;
  std::string_view line;
  RowBuffer v, vn;
  v.reserve(in.size_hint() / 32);
  std::vector<char> keep;  // per v: finite (drop_invalid only)
  std::vector<char> keep_n;
  bool content = false;
  while (in.next_line(line)) {
    line = trim(line);
    if (line.empty()) continue;
    content = true;
    if (line.size() < 2 || line[0] != 'v') continue;
    const bool is_normal = line[1] == 'n';
    if (!(is_blank(line[1]) || (is_normal && line.size() > 2 && is_blank(line[2])))) continue;
    split(strip_comment(line), tok);
    if (tok.size() < 4) {
      fail_line(path, in.line(),
                std::string("expected x y z after '") + (is_normal ? "vn" : "v") + "', found " +
                    std::to_string(tok.size() - 1) + " values");
    }
    double x[3];
    for (std::size_t i = 0; i < 3; ++i) {
      if (!parse_double(tok[i + 1], x[i])) fail_line(path, in.line(), non_numeric(tok[i + 1]));
    }
    const bool finite = std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
    if (!finite && !opt.drop_invalid) {
      fail_line(path, in.line(), is_normal ? "non-finite normal" : "non-finite coordinate");
    }
    (is_normal ? vn : v).push(x);
    if (opt.drop_invalid) (is_normal ? keep_n : keep).push_back(finite ? 1 : 0);
  }
  if (!content) fail_line(path, 1, "empty file");
  const bool normals = v.size() > 0 && vn.size() == v.size();
  if (!normals) vn.clear();
  if (opt.drop_invalid) {
    if (normals) {
      for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = static_cast<char>(keep[i] && keep_n[i]);
    }
    const auto kept = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
    if (kept < keep.size()) {
      info.dropped_invalid += keep.size() - kept;
      v.compact(keep);
      if (normals) vn.compact(keep);
    }
  }
  PointCloud cloud;
  cloud.points = v.take();
  cloud.normals = vn.take();
  if (cloud.points.rows() == 0) cloud.normals.resize(0, 3);
  return cloud;
}

// ---------------------------------------------------------------------------
// PLY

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

// ---------------------------------------------------------------------------
// Output helpers

/// Appends the little-endian bytes of a float.
inline char* put_f32(char* p, double value) {
  const auto f = static_cast<float>(value);
  std::uint32_t u = 0;
  std::memcpy(&u, &f, 4);
  for (int i = 0; i < 4; ++i) *p++ = static_cast<char>((u >> (8 * i)) & 0xffu);
  return p;
}

/// Appends the little-endian bytes of an int32.
inline char* put_i32(char* p, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  for (int i = 0; i < 4; ++i) *p++ = static_cast<char>((u >> (8 * i)) & 0xffu);
  return p;
}

void append_number(std::string& s, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);  // as %.9g
  s.append(buf, r.ptr);
}

void append_number(std::string& s, std::size_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

/// Temporarily silences OpenMesh's log streams.
class QuietOpenMesh {
 public:
  QuietOpenMesh() : err_(omerr().is_enabled()), log_(omlog().is_enabled()), out_(omout().is_enabled()) {
    omerr().disable();
    omlog().disable();
    omout().disable();
  }
  ~QuietOpenMesh() {
    if (err_) omerr().enable();
    if (log_) omlog().enable();
    if (out_) omout().enable();
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  bool err_, log_, out_;
};

/// Double precision points, so that read_triangle_mesh keeps the file's digits.
struct MeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

}  // namespace

// ---------------------------------------------------------------------------
// Public API

Format parse_format(const std::string& name) {
  const std::string s = lower(name);
  if (s == "auto") return Format::Auto;
  if (s == "ply") return Format::Ply;
  if (s == "off") return Format::Off;
  if (s == "obj") return Format::Obj;
  if (s == "xyz" || s == "pts" || s == "txt") return Format::Xyz;
  throw std::invalid_argument("unknown format '" + name + "' (expected auto, ply, off, obj, xyz, pts or txt)");
}

Format format_from_extension(const std::string& path) {
  const std::string ext = extension_of(path);
  Format f = Format::Auto;
  if (!ext.empty()) {
    try {
      f = parse_format(ext.substr(1));
    } catch (const std::invalid_argument&) {
      f = Format::Auto;
    }
  }
  if (f == Format::Auto) {
    throw IoError(path +
                  ": unknown format: " + (ext.empty() ? std::string("no file extension") : "extension " + quote(ext)) +
                  " (expected .ply, .off, .obj, .xyz, .pts or .txt)");
  }
  return f;
}

PointCloud read_point_cloud(const std::string& path, const ReadOptions& opt, ReadInfo* info) {
  const Format format = opt.format == Format::Auto ? format_from_extension(path) : opt.format;
  InputFile in(path);
  if (in.blank()) fail_line(path, 1, "empty file");
  ReadInfo local;
  ReadInfo& out = info != nullptr ? *info : local;
  out = ReadInfo{};
  switch (format) {
    case Format::Ply:
      return read_ply(path, in, opt, out);
    case Format::Off:
      return read_off(path, in, opt, out);
    case Format::Obj:
      return read_obj(path, in, opt, out);
    case Format::Xyz:
      return read_xyz(path, in, opt, out);
    case Format::Auto:
      break;
  }
  throw IoError(path + ": unknown format");
}

TriangleMesh read_triangle_mesh(const std::string& path) {
  // OpenMesh's readers run on uninitialized counts for some malformed
  // files (an OFF without its counts line hangs now and then): check the
  // file with our own reader first, which also gives the path:line message.
  const std::string ext = extension_of(path);
  if (ext == ".off" || ext == ".ply" || ext == ".obj") read_point_cloud(path);
  OmMesh mesh;
  bool ok = false;
  try {
    if (extension_of(path) == ".off") {
      // OpenMesh's OFF reader does not know `#` comments: hand it the file
      // without them.
      InputFile in(path);
      std::string text;
      text.reserve(in.size_hint());
      std::string_view line;
      while (in.next_line(line)) {
        line = strip_comment(line);
        if (trim(line).empty()) continue;
        text.append(line.data(), line.size());
        text += '\n';
      }
      std::istringstream is(std::move(text));
      OpenMesh::IO::Options options;
      QuietOpenMesh quiet;
      ok = OpenMesh::IO::read_mesh(mesh, is, "off", options);
    } else {
      InputFile probe(path);  // a missing file gets a clear message
      QuietOpenMesh quiet;
      ok = OpenMesh::IO::read_mesh(mesh, path);
    }
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    throw IoError(path + ": cannot read mesh: " + e.what());
  }
  if (!ok) throw IoError(path + ": cannot read mesh (unsupported format or malformed file)");
  // OpenMesh "succeeds" on some malformed files with an empty mesh.
  if (mesh.n_vertices() == 0) throw IoError(path + ": cannot read mesh: no vertices");

  TriangleMesh out;
  out.vertices.resize(static_cast<Eigen::Index>(mesh.n_vertices()), 3);
  for (const auto vh : mesh.vertices()) {
    const auto& p = mesh.point(vh);
    for (int c = 0; c < 3; ++c) out.vertices(vh.idx(), c) = p[c];
  }
  out.faces.resize(static_cast<Eigen::Index>(mesh.n_faces()), 3);
  Eigen::Index row = 0;
  for (const auto fh : mesh.faces()) {
    int c = 0;
    for (const auto vh : mesh.fv_range(fh)) {
      if (c < 3) out.faces(row, c) = vh.idx();
      ++c;
    }
    if (c == 3) ++row;
  }
  out.faces.conservativeResize(row, 3);
  return out;
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  FEATLINE_CHECK(static_cast<bool>(write), "write_file_atomically: no writer given");
  static std::atomic<unsigned> counter{0};
  const std::string tmp =
      path + ".tmp." + std::to_string(static_cast<long long>(::getpid())) + "." + std::to_string(counter.fetch_add(1));
  errno = 0;
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(path + ": cannot write: " + errno_text(errno));
  auto discard = [&] {
    if (out.is_open()) out.close();
    std::remove(tmp.c_str());
  };
  try {
    write(out);
  } catch (...) {
    discard();
    throw;
  }
  errno = 0;
  out.flush();
  if (!out) {
    const int err = errno;
    discard();
    throw IoError(path + ": cannot write: " + (err != 0 ? errno_text(err) : "stream error"));
  }
  out.close();
  if (!out) {
    const int err = errno;
    discard();
    throw IoError(path + ": cannot write: " + (err != 0 ? errno_text(err) : "error closing the file"));
  }
  if (OutputBatch::current_ != nullptr) {  // renamed with the batch
    OutputBatch::current_->pending_.emplace_back(tmp, path);
    return;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    discard();
    throw IoError(path + ": cannot write: " + errno_text(err));
  }
}

thread_local OutputBatch* OutputBatch::current_ = nullptr;

OutputBatch::OutputBatch() : outer_(current_) { current_ = this; }

OutputBatch::~OutputBatch() {
  current_ = outer_;
  for (const auto& [tmp, path] : pending_) std::remove(tmp.c_str());
}

void OutputBatch::commit() {
  FEATLINE_CHECK(current_ == this, "OutputBatch::commit: not the innermost batch");
  current_ = outer_;
  std::vector<std::pair<std::string, std::string>> pending;
  pending.swap(pending_);
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (std::rename(pending[i].first.c_str(), pending[i].second.c_str()) != 0) {
      const int err = errno;
      for (std::size_t j = i; j < pending.size(); ++j) std::remove(pending[j].first.c_str());
      throw IoError(pending[i].second + ": cannot write: " + errno_text(err));
    }
  }
}

namespace {

// Header of the lines PLY (write_lines, write_polylines).
std::string lines_ply_header(std::size_t num_vertices, std::size_t num_edges) {
  std::string h =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment featline lines\n"
      "element vertex ";
  append_number(h, num_vertices);
  h += "\n"
       "property float x\n"
       "property float y\n"
       "property float z\n"
       "element edge ";
  append_number(h, num_edges);
  h += "\n"
       "property int vertex1\n"
       "property int vertex2\n"
       "property uchar kind\n"
       "end_header\n";
  return h;
}

}  // namespace

void write_labels_ply(const std::string& path, const PointCloud& cloud, const FeatureResult& result) {
  const auto n = static_cast<Eigen::Index>(cloud.size());
  FEATLINE_CHECK(result.normals.rows() == n, "write_labels_ply: result.normals must have one row per point");
  FEATLINE_CHECK(result.curvature.size() == n, "write_labels_ply: result.curvature must have one value per point");
  FEATLINE_CHECK(result.crease_penalty.size() == n,
                 "write_labels_ply: result.crease_penalty must have one value per point");
  FEATLINE_CHECK(result.border_penalty.size() == n,
                 "write_labels_ply: result.border_penalty must have one value per point");
  FEATLINE_CHECK(result.corner_penalty.size() == n,
                 "write_labels_ply: result.corner_penalty must have one value per point");
  FEATLINE_CHECK(result.labels.size() == cloud.size(), "write_labels_ply: result.labels must have one value per point");
  const bool rec = result.recovered;
  FEATLINE_CHECK(!rec || (result.recovery.positions.rows() == n && result.recovery.side.size() == cloud.size()),
                 "write_labels_ply: result.recovery must have one position and side per point");

  std::string header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment featline labels\n"
      "element vertex ";
  append_number(header, cloud.size());
  header +=
      "\n"
      "property float x\n"
      "property float y\n"
      "property float z\n"
      "property float nx\n"
      "property float ny\n"
      "property float nz\n"
      "property float curvature\n"
      "property float crease_penalty\n"
      "property float border_penalty\n"
      "property float corner_penalty\n"
      "property uchar label\n";
  if (rec)
    header +=
        "property float rx\n"
        "property float ry\n"
        "property float rz\n"
        "property int side\n";
  header += "end_header\n";
  const std::size_t kRecord = 10 * 4 + 1 + (rec ? 16 : 0);
  std::string buf(header.size() + kRecord * cloud.size(), '\0');
  std::memcpy(buf.data(), header.data(), header.size());
  char* const records = buf.data() + header.size();
  // Fixed-size records at fixed offsets: filled in parallel, same bytes.
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    char* p = records + static_cast<std::size_t>(i) * kRecord;
    for (int c = 0; c < 3; ++c) p = put_f32(p, cloud.points(i, c));
    for (int c = 0; c < 3; ++c) p = put_f32(p, result.normals(i, c));
    p = put_f32(p, result.curvature[i]);
    p = put_f32(p, result.crease_penalty[i]);
    p = put_f32(p, result.border_penalty[i]);
    p = put_f32(p, result.corner_penalty[i]);
    *p++ = static_cast<char>(result.labels[static_cast<std::size_t>(i)]);
    if (rec) {
      for (int c = 0; c < 3; ++c) p = put_f32(p, result.recovery.positions(i, c));
      p = put_i32(p, result.recovery.side[static_cast<std::size_t>(i)]);
    }
  }
  write_file_atomically(path,
                        [&](std::ostream& os) { os.write(buf.data(), static_cast<std::streamsize>(buf.size())); });
}

void write_enriched_ply(const std::string& path, const Points& points, const Points& normals,
                        const std::vector<std::uint8_t>& added) {
  const auto n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(static_cast<std::size_t>(normals.rows()) == n && added.size() == n,
                 "write_enriched_ply: points, normals and added must have one row per point");
  std::string header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment featline enriched\n"
      "element vertex ";
  append_number(header, n);
  header +=
      "\n"
      "property float x\n"
      "property float y\n"
      "property float z\n"
      "property float nx\n"
      "property float ny\n"
      "property float nz\n"
      "property uchar added\n"
      "end_header\n";
  constexpr std::size_t kRecord = 6 * 4 + 1;
  std::string buf(header.size() + kRecord * n, '\0');
  std::memcpy(buf.data(), header.data(), header.size());
  char* const records = buf.data() + header.size();
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(n); ++i) {
    char* p = records + static_cast<std::size_t>(i) * kRecord;
    for (int c = 0; c < 3; ++c) p = put_f32(p, points(i, c));
    for (int c = 0; c < 3; ++c) p = put_f32(p, normals(i, c));
    *p = static_cast<char>(added[static_cast<std::size_t>(i)]);
  }
  write_file_atomically(path,
                        [&](std::ostream& os) { os.write(buf.data(), static_cast<std::streamsize>(buf.size())); });
}

void write_lines(const std::string& path, const PointCloud& cloud, const FeatureResult& result) {
  const std::string ext = extension_of(path);
  if (ext != ".ply" && ext != ".obj") {
    throw IoError(path + ": unknown lines format: extension " + quote(ext) + " (expected .ply or .obj)");
  }
  const std::size_t n = cloud.size();
  const Points& xyz = result.recovered ? result.recovery.positions : cloud.points;
  FEATLINE_CHECK(static_cast<std::size_t>(xyz.rows()) == n,
                 "write_lines: result.recovery.positions must have one row per point");
  // New vertex ids: the points on a pattern, in ascending point id.
  std::vector<std::int32_t> index(n, -1);
  auto mark = [&](const std::vector<Edge>& edges) {
    for (const Edge& e : edges) {
      FEATLINE_CHECK(e.a >= 0 && static_cast<std::size_t>(e.a) < n && e.b >= 0 && static_cast<std::size_t>(e.b) < n,
                     "write_lines: edge endpoint out of range");
      index[e.a] = 0;
      index[e.b] = 0;
    }
  };
  mark(result.crease_edges);
  mark(result.border_edges);
  std::vector<std::int32_t> used;
  for (std::size_t i = 0; i < n; ++i) {
    if (index[i] == 0) {
      index[i] = static_cast<std::int32_t>(used.size());
      used.push_back(static_cast<std::int32_t>(i));
    }
  }

  std::string buf;
  if (ext == ".ply") {
    const std::size_t num_edges = result.crease_edges.size() + result.border_edges.size();
    buf = lines_ply_header(used.size(), num_edges);
    const std::size_t header = buf.size();
    buf.resize(header + 12 * used.size() + 9 * num_edges);
    char* p = buf.data() + header;
    for (const std::int32_t i : used) {
      for (int c = 0; c < 3; ++c) p = put_f32(p, xyz(i, c));
    }
    auto put_edges = [&](const std::vector<Edge>& edges, FeatureKind kind) {
      for (const Edge& e : edges) {
        p = put_i32(p, index[e.a]);
        p = put_i32(p, index[e.b]);
        *p++ = static_cast<char>(kind);
      }
    };
    put_edges(result.crease_edges, FeatureKind::Crease);
    put_edges(result.border_edges, FeatureKind::Border);
  } else {
    buf = "# featline lines\n";
    buf.reserve(buf.size() + 40 * used.size());
    for (const std::int32_t i : used) {
      buf += 'v';
      for (int c = 0; c < 3; ++c) {
        buf += ' ';
        append_number(buf, xyz(i, c));
      }
      buf += '\n';
    }
    std::size_t creases = 0, borders = 0;
    for (const Strip& s : result.strips) {
      const bool crease = s.kind == FeatureKind::Crease;
      buf += crease ? "o crease_" : "o border_";
      append_number(buf, crease ? creases++ : borders++);
      buf += "\nl";
      auto put = [&](std::int32_t v) {
        FEATLINE_CHECK(v >= 0 && static_cast<std::size_t>(v) < n && index[v] >= 0,
                       "write_lines: strip vertex is not on an edge");
        buf += ' ';
        append_number(buf, static_cast<std::size_t>(index[v]) + 1);
      };
      for (const std::int32_t v : s.vertices) put(v);
      if (s.closed && !s.vertices.empty()) put(s.vertices.front());
      buf += '\n';
    }
  }
  write_file_atomically(path,
                        [&](std::ostream& os) { os.write(buf.data(), static_cast<std::streamsize>(buf.size())); });
}

void write_polylines(const std::string& path, const std::vector<Points>& lines, const std::vector<bool>& closed,
                     const std::vector<FeatureKind>& kinds) {
  const std::string ext = extension_of(path);
  if (ext != ".ply" && ext != ".obj") {
    throw IoError(path + ": unknown lines format: extension " + quote(ext) + " (expected .ply or .obj)");
  }
  FEATLINE_CHECK(closed.size() == lines.size() && kinds.size() == lines.size(),
                 "write_polylines: lines, closed and kinds differ in size");
  std::size_t num_vertices = 0, num_edges = 0;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const auto m = static_cast<std::size_t>(lines[l].rows());
    num_vertices += m;
    num_edges += m < 2 ? 0 : (closed[l] && m > 2 ? m : m - 1);
  }
  std::string buf;
  if (ext == ".ply") {
    buf = lines_ply_header(num_vertices, num_edges);
    const std::size_t header = buf.size();
    buf.resize(header + 12 * num_vertices + 9 * num_edges);
    char* p = buf.data() + header;
    for (const Points& line : lines)
      for (Eigen::Index i = 0; i < line.rows(); ++i)
        for (int c = 0; c < 3; ++c) p = put_f32(p, line(i, c));
    std::int32_t first = 0;
    for (std::size_t l = 0; l < lines.size(); ++l) {
      const auto m = static_cast<std::int32_t>(lines[l].rows());
      const std::int32_t count = m < 2 ? 0 : (closed[l] && m > 2 ? m : m - 1);
      for (std::int32_t e = 0; e < count; ++e) {
        p = put_i32(p, first + e);
        p = put_i32(p, first + (e + 1) % m);
        *p++ = static_cast<char>(kinds[l]);
      }
      first += m;
    }
  } else {
    buf = "# featline lines\n";
    for (const Points& line : lines)
      for (Eigen::Index i = 0; i < line.rows(); ++i) {
        buf += 'v';
        for (int c = 0; c < 3; ++c) {
          buf += ' ';
          append_number(buf, line(i, c));
        }
        buf += '\n';
      }
    std::size_t first = 1, creases = 0, borders = 0;
    for (std::size_t l = 0; l < lines.size(); ++l) {
      const auto m = static_cast<std::size_t>(lines[l].rows());
      const bool crease = kinds[l] == FeatureKind::Crease;
      buf += crease ? "o crease_" : "o border_";
      append_number(buf, crease ? creases++ : borders++);
      buf += '\n';
      if (m >= 2) {
        buf += 'l';
        for (std::size_t i = 0; i < m; ++i) {
          buf += ' ';
          append_number(buf, first + i);
        }
        if (closed[l] && m > 2) {
          buf += ' ';
          append_number(buf, first);
        }
        buf += '\n';
      }
      first += m;
    }
  }
  write_file_atomically(path,
                        [&](std::ostream& os) { os.write(buf.data(), static_cast<std::streamsize>(buf.size())); });
}

MeshWriteInfo write_triangle_mesh(const std::string& path, const Points& vertices,
                                  const std::vector<std::array<std::int32_t, 3>>& triangles) {
  const std::string ext = extension_of(path);
  if (ext != ".ply" && ext != ".off" && ext != ".obj" && ext != ".stl") {
    throw IoError(path + ": unknown mesh format: extension " + quote(ext) + " (expected .ply, .off, .obj or .stl)");
  }
  const auto nv = static_cast<std::size_t>(vertices.rows());
  for (const auto& t : triangles)
    for (const std::int32_t v : t)
      FEATLINE_CHECK(v >= 0 && static_cast<std::size_t>(v) < nv, "write_triangle_mesh: vertex id out of range");
  std::vector<std::array<std::int32_t, 3>> tri = triangles;
  orient_consistently(tri);
  MeshWriteInfo info;
  OmMesh mesh;
  {
    QuietOpenMesh quiet;
    std::vector<OmMesh::VertexHandle> vh(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      vh[i] = mesh.add_vertex(OmMesh::Point(vertices(r, 0), vertices(r, 1), vertices(r, 2)));
    }
    for (const auto& t : tri) {
      const auto f = mesh.add_face(vh[static_cast<std::size_t>(t[0])], vh[static_cast<std::size_t>(t[1])],
                                   vh[static_cast<std::size_t>(t[2])]);
      ++(f.is_valid() ? info.faces : info.dropped_faces);
    }
  }
  const std::string format = ext.substr(1);
  write_file_atomically(path, [&](std::ostream& os) {
    QuietOpenMesh quiet;
    OpenMesh::IO::Options wopt;
    if (format == "ply" || format == "stl") wopt += OpenMesh::IO::Options::Binary;
    if (!OpenMesh::IO::write_mesh(mesh, os, format, wopt))
      throw IoError(path + ": cannot write: OpenMesh's " + format + " writer failed");
  });
  return info;
}

}  // namespace featline
