#pragma once
/// @file fuzz_reader.h
/// The shared part of the reader fuzz targets. The input bytes go to a
/// per-process temporary file that read_point_cloud reads with its format
/// forced, once failing on NaN/Inf and once dropping them. IoError is the
/// expected outcome of bad bytes; any other exception, a sanitizer report or
/// a broken invariant of the result stops the fuzzer.

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "featline/io.h"

namespace featline::fuzz {

/// Stops the fuzzer (a crash it records) when an invariant does not hold.
inline void require(bool ok) {
  if (!ok) __builtin_trap();
}

/// The directory of the temporary files: $TMPDIR when set, else /dev/shm
/// (in memory) when writable, else /tmp.
inline std::string temp_dir() {
  const char* env = std::getenv("TMPDIR");
  if (env != nullptr && *env != '\0') return env;
  return ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
}

/// A file name private to this process (the suffix its extension); every
/// file named is removed at a normal exit.
inline std::string temp_path(const std::string& suffix) {
  struct Names {
    std::string base = temp_dir() + "/featline_fuzz_" + std::to_string(::getpid());
    std::vector<std::string> made;
    ~Names() {
      for (const std::string& p : made) std::remove(p.c_str());
    }
  };
  static Names names;
  const std::string path = names.base + suffix;
  if (std::find(names.made.begin(), names.made.end(), path) == names.made.end()) names.made.push_back(path);
  return path;
}

/// Writes the bytes to temp_path(suffix) and returns the path.
inline std::string write_temp(std::string_view bytes, const std::string& suffix) {
  const std::string path = temp_path(suffix);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  const bool ok = bytes.empty() || std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  if (std::fclose(f) != 0 || !ok) std::abort();
  return path;
}

/// What read_point_cloud promises for a cloud it returns.
inline void check_cloud(const PointCloud& cloud) {
  require(cloud.normals.rows() == 0 || cloud.normals.rows() == cloud.points.rows());
  require(cloud.points.allFinite() && cloud.normals.allFinite());
}

/// Reads the bytes as `format`: failing on NaN/Inf, then dropping them. A
/// strict read that succeeds must give the same cloud when dropping.
inline void read_both_ways(std::string_view bytes, Format format) {
  const std::string path = write_temp(bytes, ".in");
  ReadOptions opt;
  opt.format = format;
  PointCloud strict;
  bool strict_ok = false;
  try {
    ReadInfo info;
    strict = read_point_cloud(path, opt, &info);
    strict_ok = true;
    check_cloud(strict);
    require(info.dropped_invalid == 0);
  } catch (const IoError&) {
  }
  opt.drop_invalid = true;
  try {
    ReadInfo info;
    const PointCloud lenient = read_point_cloud(path, opt, &info);
    check_cloud(lenient);
    if (strict_ok) {
      require(info.dropped_invalid == 0);
      require(lenient.points.rows() == strict.points.rows() && lenient.normals.rows() == strict.normals.rows());
      require(lenient.points == strict.points && lenient.normals == strict.normals);
    }
  } catch (const IoError&) {
    require(!strict_ok);
  }
}

/// The input with its PLY format line (the second line, when it is one)
/// replaced, so that a target stays on one encoding: ascii, or binary in
/// the endianness the line names (little unless it says "big").
inline std::string with_ply_format(const std::uint8_t* data, std::size_t size, bool binary) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  const std::size_t first = in.find('\n');
  if (first == std::string_view::npos) return std::string(in);
  const std::size_t second = in.find('\n', first + 1);
  const std::string_view line =
      in.substr(first + 1, second == std::string_view::npos ? std::string_view::npos : second - first - 1);
  if (line.substr(0, 7) != "format ") return std::string(in);
  const char* format = !binary                                      ? "format ascii 1.0"
                       : line.find("big") != std::string_view::npos ? "format binary_big_endian 1.0"
                                                                    : "format binary_little_endian 1.0";
  std::string out(in.substr(0, first + 1));
  out += format;
  if (second != std::string_view::npos) out += in.substr(second);
  return out;
}

}  // namespace featline::fuzz
