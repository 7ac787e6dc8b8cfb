/// @file point_readers.cpp
/// The text point readers (XYZ/PTS/TXT, OFF, OBJ) and read_point_cloud,
/// which picks a reader by format (io.h). They stream the file line by line
/// through one reusable buffer, so the memory they touch is little more than
/// the cloud they return.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "featline/io.h"
#include "io/point_sink.h"
#include "io/readers.h"
#include "io/text.h"

namespace featline {
namespace io {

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
namespace {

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

}  // namespace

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

}  // namespace io

// ---------------------------------------------------------------------------
// Public API

using io::extension_of;
using io::fail_line;
using io::InputFile;
using io::lower;
using io::quote;
using io::read_obj;
using io::read_off;
using io::read_ply;
using io::read_xyz;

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

}  // namespace featline
