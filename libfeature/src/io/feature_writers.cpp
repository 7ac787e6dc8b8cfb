/// @file feature_writers.cpp
/// The writers of the output contract (io.h): LABELS.ply, ENRICHED.ply and
/// the feature lines as PLY or OBJ polylines. Each builds the whole file in
/// memory and writes it once, atomically.

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "featline/io.h"
#include "io/text.h"

namespace featline {
namespace {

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

using io::extension_of;
using io::quote;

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

}  // namespace featline
