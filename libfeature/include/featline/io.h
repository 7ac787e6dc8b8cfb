#pragma once
/// @file io.h
/// Point cloud readers (PLY, OFF, OBJ, XYZ/PTS/TXT), a triangle mesh reader,
/// the writers of the output contract (LABELS.ply, LINES.ply/obj) and
/// atomic file output. Only this module and the tools touch files.
/// Every failure throws IoError with a one-line message:
/// - `path:LINE: what` for text (LINE 1-based; PLY header lines included),
/// - `path: ELEMENT N: what` for binary PLY data (N 0-based, e.g. `vertex 12`),
/// - `path: header: what` for a PLY header that lacks something as a whole
///   (end_header, the vertex element, x/y/z),
/// - `path: cannot open: <strerror>`, `path: unknown format: ...`,
///   `path: cannot write: ...` otherwise.

#include <array>
#include <functional>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include "featline/result.h"
#include "featline/types.h"

namespace featline {

/// Input file format.
enum class Format { Auto, Ply, Off, Obj, Xyz };

/// Parses "ply", "off", "obj", "xyz", "pts", "txt" and "auto"
/// (case-insensitive); throws std::invalid_argument for anything else.
Format parse_format(const std::string& name);

/// The format named by a path's extension (case-insensitive: .ply, .off,
/// .obj, .xyz, .pts, .txt); throws IoError when there is none or it is unknown.
Format format_from_extension(const std::string& path);

/// Options of read_point_cloud.
struct ReadOptions {
  Format format = Format::Auto;  ///< Auto: from the file extension
  bool drop_invalid = false;     ///< drop NaN/Inf points instead of failing
};

/// What the reader noticed besides the points (reset by every read).
struct ReadInfo {
  std::size_t dropped_invalid = 0;   ///< NaN/Inf points dropped (drop_invalid)
  std::size_t ignored_elements = 0;  ///< other PLY/OFF elements skipped (faces, ...)
};

/// Reads a point cloud; the format comes from opt.format or the extension.
/// - PLY: ascii, binary_little_endian, binary_big_endian; vertex x y z as any
///   scalar type (char ... double, int8 ... float64), optional nx ny nz (or
///   normal_x normal_y normal_z); other properties, list properties and
///   elements (before or after the vertices) are skipped. ASCII values keep
///   their decimal digits whatever the declared type; one element per line.
/// - OFF (also NOFF, COFF, CNOFF, ST prefix): `#` comments, counts on their
///   own line or after the keyword; vertices read, faces counted (one per
///   line) but ignored; data beyond the declared counts is an error.
/// - OBJ: `v x y z [w ...]` lines, and `vn` as normals when there is one per
///   `v`; everything else ignored.
/// - XYZ/PTS/TXT: `x y z` or `x y z nx ny nz` per line, `#` comments, blank
///   lines; a first line holding one integer is a point count, checked
///   against the lines that follow.
/// Normals are set only when every point has one; they are kept as given.
/// Non-finite coordinates or normals are an error unless opt.drop_invalid,
/// which drops those points and counts them in info->dropped_invalid.
/// @param[in] path  file to read
/// @param[in] opt   format override and NaN/Inf policy
/// @param[out] info optional: dropped points and skipped elements
/// @return N x 3 points and N x 3 (or 0 x 3) normals, in file order
/// @throws IoError on a missing or empty file, unknown format or malformed content.
PointCloud read_point_cloud(const std::string& path, const ReadOptions& opt = {}, ReadInfo* info = nullptr);

/// A triangle mesh: vertices and faces (polygons are fanned into triangles).
struct TriangleMesh {
  Points vertices;                                               ///< V x 3
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces;  ///< F x 3
};

/// Reads a triangle mesh (OFF, PLY, OBJ, STL) through OpenMesh; `#` comments
/// in OFF files are removed first (OpenMesh's OFF reader does not know them).
/// OpenMesh parses some formats (OFF among them) in single precision.
/// @throws IoError when the file is missing, unreadable or has no vertices.
TriangleMesh read_triangle_mesh(const std::string& path);

/// Writes `path` atomically: `write` fills a stream on a temporary file in
/// the same directory, which is renamed over `path` only after `write`
/// returned and the stream was flushed without error. On any failure the
/// temporary is removed, an existing `path` is left untouched, and IoError
/// (or the exception `write` threw) propagates.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// All or none of several outputs: while a batch is alive, every
/// write_file_atomically on this thread (so every writer of this header and
/// of featline::render) leaves its file complete under its temporary name;
/// commit() then renames them all. A batch destroyed without commit (an
/// exception on the way) removes its temporaries, so no output is touched.
/// Batches nest; commit the innermost first.
class OutputBatch {
 public:
  OutputBatch();
  ~OutputBatch();
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  /// Renames every file written since the batch began over its target.
  /// @throws IoError when a rename fails (the files not yet renamed are
  ///         removed; those renamed before stay).
  void commit();

 private:
  friend void write_file_atomically(const std::string&, const std::function<void(std::ostream&)>&);
  static thread_local OutputBatch* current_;
  OutputBatch* outer_;
  std::vector<std::pair<std::string, std::string>> pending_;  // (temporary, target)
};

/// Writes LABELS.ply (binary little endian, `comment featline labels`), one
/// 41-byte vertex per input point in input order: float x y z (cloud.points),
/// float nx ny nz (result.normals), float curvature, float crease_penalty,
/// float border_penalty, float corner_penalty, uchar label; when
/// result.recovered also float rx ry rz (result.recovery.positions) and int
/// side (result.recovery.side), 57 bytes per vertex.
/// Precondition (FEATLINE_CHECK): every per-point array of result has
/// cloud.size() entries.
void write_labels_ply(const std::string& path, const PointCloud& cloud, const FeatureResult& result);

/// Writes ENRICHED.ply (binary little endian, `comment featline enriched`):
/// per point float x y z, float nx ny nz and uchar added (enum
/// Added: 0 input, 1 line, 2 crease plane, 3 corner plane), 25 bytes, in
/// the order given. Written atomically.
/// @throws IoError when writing fails; std::invalid_argument when the
///         arrays differ in length.
void write_enriched_ply(const std::string& path, const Points& points, const Points& normals,
                        const std::vector<std::uint8_t>& added);

/// Writes the pruned patterns as polylines, by extension (case-insensitive):
/// - .ply: binary little endian; `vertex` (float x y z) and `edge`
///   (int vertex1, int vertex2, uchar kind: 1 crease, 2 border), crease
///   edges first, then border edges, each in result order.
/// - .obj: `# featline lines`, `v` lines (%.9g), then per strip one
///   `o crease_N` / `o border_N` (N counted per kind from 0) and one `l`
///   line (1-based; a loop repeats its first vertex at the end).
/// Only points on an edge of result.crease_edges or result.border_edges are
/// written as vertices, in ascending point id, at their recovered positions
/// when result.recovered (junctions at the recovered corners), else at
/// cloud.points. The bytes are deterministic.
/// @throws IoError for another extension or when writing fails.
void write_lines(const std::string& path, const PointCloud& cloud, const FeatureResult& result);

/// What write_triangle_mesh wrote.
struct MeshWriteInfo {
  std::size_t faces = 0;          ///< triangles written
  std::size_t dropped_faces = 0;  ///< triangles OpenMesh's manifold mesh could not take (non-manifold edges)
};

/// Writes a triangle mesh through OpenMesh's writers, by extension: .ply
/// (binary), .off, .obj, .stl (binary). The triangles are first oriented
/// consistently across every edge shared by exactly two of them; triangles
/// that would make an edge or vertex non-manifold are dropped and counted.
/// Written atomically (write_file_atomically).
/// @throws IoError for another extension or when writing fails.
MeshWriteInfo write_triangle_mesh(const std::string& path, const Points& vertices,
                                  const std::vector<std::array<std::int32_t, 3>>& triangles);

/// Writes polylines in the formats of write_lines: line l has lines[l].rows()
/// vertices, joins its last vertex to its first when closed[l] (and it has
/// more than 2), and is of kind kinds[l]. Vertices are numbered line by line.
/// @throws IoError for another extension than .ply/.obj or when writing fails.
void write_polylines(const std::string& path, const std::vector<Points>& lines, const std::vector<bool>& closed,
                     const std::vector<FeatureKind>& kinds);

}  // namespace featline
