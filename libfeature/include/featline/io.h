#pragma once
/// @file io.h
/// Point cloud readers (PLY, OFF, OBJ, XYZ/PTS/TXT), a triangle mesh reader,
/// the writers of the output contract (LABELS.ply, LINES.ply/obj) and
/// atomic file output. Only this module and the tools touch files.
/// Every failure throws IoError with a one-line message `path:line: what`
/// (text formats) or `path: vertex N: what` / `path: header: what`.

#include "featline/feature_result.h"
#include "featline/types.h"

#include <functional>
#include <iosfwd>
#include <string>

namespace featline {

/// Input file format.
enum class Format { Auto, Ply, Off, Obj, Xyz };

/// Parses "ply", "off", "obj", "xyz", "pts", "txt" (case-insensitive);
/// throws std::invalid_argument for anything else.
Format parse_format(const std::string& name);

/// The format named by a path's extension; throws IoError when unknown.
Format format_from_extension(const std::string& path);

/// Options of read_point_cloud.
struct ReadOptions {
  Format format = Format::Auto;  ///< Auto: from the file extension
  bool drop_invalid = false;     ///< drop NaN/Inf points instead of failing
};

/// What the reader noticed besides the points.
struct ReadInfo {
  std::size_t dropped_invalid = 0;  ///< NaN/Inf points dropped (drop_invalid)
  std::size_t ignored_elements = 0; ///< other PLY/OFF elements skipped (faces, ...)
};

/// Reads a point cloud.
/// - PLY: ascii, binary_little_endian, binary_big_endian; vertex x y z as any
///   scalar type, optional nx ny nz; other properties, list properties and
///   elements are skipped.
/// - OFF (also NOFF, COFF, CNOFF): vertices, faces ignored.
/// - OBJ: `v x y z` lines (and `vn` when one per vertex), the rest ignored.
/// - XYZ/PTS/TXT: whitespace separated `x y z [nx ny nz]` per line, `#` comments.
/// Non-finite coordinates are an error unless opt.drop_invalid.
/// @throws IoError on a missing file, unknown format or malformed content.
PointCloud read_point_cloud(const std::string& path, const ReadOptions& opt = {},
                            ReadInfo* info = nullptr);

/// A triangle mesh: vertices and faces (polygons are fanned into triangles).
struct TriangleMesh {
  Points vertices;                                              ///< V x 3
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces; ///< F x 3
};

/// Reads a triangle mesh (OFF, PLY, OBJ, STL) through OpenMesh.
/// @throws IoError when the file is missing or unreadable.
TriangleMesh read_triangle_mesh(const std::string& path);

/// Writes `path` atomically: `write` fills a stream on a temporary file in
/// the same directory, which is renamed over `path` only after `write`
/// returned and the stream was flushed without error. On any failure the
/// temporary is removed, an existing `path` is left untouched, and IoError
/// (or the exception `write` threw) propagates.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

/// Writes LABELS.ply (binary little endian), one vertex per input point in
/// input order: float x y z, float nx ny nz, float curvature,
/// float crease_penalty, float border_penalty, float corner_penalty,
/// uchar label.
void write_labels_ply(const std::string& path, const PointCloud& cloud,
                      const FeatureResult& result);

/// Writes the pruned patterns as polylines, by extension:
/// - .ply: binary little endian; `vertex` (float x y z) and `edge`
///   (int vertex1, int vertex2, uchar kind: 1 crease, 2 border).
/// - .obj: `v` lines and one `o crease_N` / `o border_N` group per strip or
///   loop with one `l` line each.
/// Only points on a pattern are written as vertices.
void write_lines(const std::string& path, const PointCloud& cloud,
                 const FeatureResult& result);

}  // namespace featline
