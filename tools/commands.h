#pragma once
// The featline subcommands: each registers its options on the CLI11 app and
// returns the function that runs it (exit code).

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "featline/io.h"

namespace featline::tools {

/// Exit codes shared by all subcommands.
enum ExitCode { kOk = 0, kFailure = 1, kUsage = 2, kBadInput = 3 };

/// Options common to every subcommand.
struct CommonOptions {
  bool quiet = false;
  int threads = 0;
};

using Runner = std::function<int()>;

/// Reads the point cloud at `path` (`format` overrides the extension when
/// not empty; `drop_invalid` drops NaN/Inf points with a warning unless
/// quiet). @throws IoError for bad input or fewer than `min_points` points
/// ("N points, " + need). `dropped` gets the number of points dropped.
PointCloud read_input(const std::string& path, const std::string& format, bool drop_invalid,
                      const CommonOptions& common, std::size_t min_points, const std::string& need,
                      std::size_t* dropped = nullptr);

/// `featline extract`: detection (paper Sec. 2, 3).
Runner add_extract(CLI::App& app, const CommonOptions& common);

/// `featline triangulate`: the Delaunay-filtered triangles as a mesh (Sec. 2.1).
Runner add_triangulate(CLI::App& app, const CommonOptions& common);

/// `featline mesh`: an advancing-front mesh that keeps the recovered features (Sec. 5.1).
Runner add_mesh(CLI::App& app, const CommonOptions& common);

/// `featline enrich`: the cloud with new points along its features (Sec. 5.2).
Runner add_enrich(CLI::App& app, const CommonOptions& common);

/// `featline render`: a picture of the cloud or a mesh with its feature lines (Fig. 1).
Runner add_render(CLI::App& app, const CommonOptions& common);

}  // namespace featline::tools
