#pragma once
/// @file readers.h
/// The point cloud reader of each format (read_point_cloud dispatches on
/// the format). Each reads `in` from its start, adds what it skipped or
/// dropped to `info` and throws IoError with the messages of io.h.

#include <string>

#include "featline/io.h"
#include "io/text.h"

namespace featline::io {

/// XYZ / PTS / TXT: `x y z [nx ny nz]` lines, an optional count line first.
PointCloud read_xyz(const std::string& path, InputFile& in, const ReadOptions& opt, ReadInfo& info);

/// OFF and its NOFF, COFF, CNOFF, ST variants (ASCII, 3D).
PointCloud read_off(const std::string& path, InputFile& in, const ReadOptions& opt, ReadInfo& info);

/// OBJ: `v` lines, `vn` lines as normals when there is one per `v`.
PointCloud read_obj(const std::string& path, InputFile& in, const ReadOptions& opt, ReadInfo& info);

/// PLY: ascii, binary_little_endian and binary_big_endian.
PointCloud read_ply(const std::string& path, InputFile& in, const ReadOptions& opt, ReadInfo& info);

}  // namespace featline::io
