// Reading a command's input cloud: the same options, warning and errors for
// every subcommand.

#include <iostream>

#include "commands.h"

namespace featline::tools {

PointCloud read_input(const std::string& path, const std::string& format, bool drop_invalid,
                      const CommonOptions& common, std::size_t min_points, const std::string& need,
                      std::size_t* dropped) {
  ReadOptions ropt;
  ropt.drop_invalid = drop_invalid;
  if (!format.empty()) ropt.format = parse_format(format);
  ReadInfo info;
  PointCloud cloud = read_point_cloud(path, ropt, &info);
  if (dropped) *dropped = info.dropped_invalid;
  if (info.dropped_invalid > 0 && !common.quiet)
    std::cerr << "featline: warning: " << path << ": dropped " << info.dropped_invalid
              << " point(s) with non-finite values\n";
  if (cloud.has_normals() && !cloud.has_usable_normals()) {
    // Placeholder columns (all zero, say): estimated like a cloud without normals.
    cloud.normals.resize(0, 3);
    if (!common.quiet)
      std::cerr << "featline: warning: " << path << ": some normals are zero or not finite; all are estimated\n";
  }
  if (cloud.size() < min_points) throw IoError(path + ": " + std::to_string(cloud.size()) + " points, " + need);
  return cloud;
}

}  // namespace featline::tools
