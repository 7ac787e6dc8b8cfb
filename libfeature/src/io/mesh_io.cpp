/// @file mesh_io.cpp
/// Triangle mesh input and output through OpenMesh (io.h).

#include "featline/io.h"

// OpenMesh's VectorT default constructor leaves its components uninitialized
// on purpose; GCC 12 then flags the property containers' push_back(T()).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <cstdint>
#include <exception>
#include <sstream>
#include <string_view>
#include <vector>

#include "geometry/triangles.h"
#include "io/text.h"

namespace featline {
namespace {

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

/// One index of an OBJ face vertex ("v", "v/t", "v//n" or "v/t/n"): a
/// non-zero integer, negative counting back from the last element read.
bool obj_index_ok(std::string_view tok, std::uint64_t count) {
  if (tok.empty()) return false;
  const bool negative = tok.front() == '-';
  if (negative) tok.remove_prefix(1);
  std::uint64_t v = 0;
  return !tok.empty() && io::parse_count(tok, v) && v >= 1 && v <= count;
}

/// Checks every face of an OBJ file against the vertices, texture
/// coordinates and normals read before it (OpenMesh's OBJ reader asserts
/// on an index out of range): path:line and the face vertex at fault.
void check_obj_faces(const std::string& path) {
  io::InputFile in(path);
  std::string_view line;
  std::vector<std::string_view> tokens;
  std::uint64_t counts[3] = {0, 0, 0};  // v, vt, vn
  while (in.next_line(line)) {
    io::split(io::strip_comment(line), tokens);
    if (tokens.empty()) continue;
    const std::string_view key = tokens[0];
    if (key == "v") ++counts[0];
    if (key == "vt") ++counts[1];
    if (key == "vn") ++counts[2];
    if (key != "f") continue;
    if (tokens.size() < 4) io::fail_line(path, in.line(), "a face needs at least 3 vertices");
    for (std::size_t k = 1; k < tokens.size(); ++k) {
      std::string_view rest = tokens[k];
      for (int part = 0; part < 3 && !rest.empty(); ++part) {
        const std::size_t slash = rest.find('/');
        const std::string_view index = rest.substr(0, slash);
        rest = slash == std::string_view::npos ? std::string_view() : rest.substr(slash + 1);
        // The vertex index is required; a texture index may be left empty ("v//n").
        const bool ok = (part > 0 && index.empty()) || obj_index_ok(index, counts[part]);
        if (!ok || (part == 2 && !rest.empty()))
          io::fail_line(path, in.line(), "face vertex " + io::quote(tokens[k]) + " names no element read before it");
        if (slash == std::string_view::npos) break;
        if (part == 2) break;
      }
    }
  }
}

}  // namespace

using io::extension_of;
using io::InputFile;
using io::quote;
using io::strip_comment;
using io::trim;

TriangleMesh read_triangle_mesh(const std::string& path) {
  // OpenMesh's readers run on uninitialized counts for some malformed
  // files (an OFF without its counts line hangs now and then): check the
  // file with our own reader first, which also gives the path:line message.
  const std::string ext = extension_of(path);
  if (ext == ".off" || ext == ".ply" || ext == ".obj") {
    // A file of no vertices is no mesh; OpenMesh's OFF reader would go on
    // to reserve for the face count it failed to read.
    if (read_point_cloud(path).size() == 0) throw IoError(path + ": cannot read mesh: no vertices");
    if (ext == ".obj") check_obj_faces(path);
  }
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
