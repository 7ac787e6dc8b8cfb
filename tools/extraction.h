#pragma once
// Feature extraction as the subcommands run it: the options of
// `featline extract` by default, progress lines, errors at the IO boundary.

#include <cstddef>
#include <string>

#include "commands.h"
#include "featline/extract.h"

namespace featline::tools {

/// Inputs at least this large print a progress line per stage (unless quiet).
constexpr std::size_t kProgressPoints = 50000;

/// A command's input cloud and its features.
struct CommandInput {
  PointCloud cloud;
  FeatureResult features;
  std::size_t dropped_invalid = 0;  ///< NaN/Inf points dropped (--drop-invalid)
  double read_ms = 0, extract_ms = 0;
  bool progress = false;  ///< the command prints progress lines
};

/// Reads `input` (read_input) and runs detection and recovery at the
/// defaults of `featline extract` on the neighbor graph `graph` ("knn" or
/// "delaunay"), as `featline mesh` and `featline enrich` do.
/// @throws IoError for bad input or too few points.
CommandInput read_and_extract(const std::string& input, const std::string& format, bool drop_invalid,
                              const std::string& graph, const CommonOptions& common);

/// Runs extract_features on `cloud` (read from `input`) with `opt`, whose
/// threads are set from `common`. With `progress`, one line per stage goes
/// to stderr (the command's convention for inputs of 50,000 points or more).
/// @throws IoError naming `input` when the Delaunay graph fails.
FeatureResult extract_for_command(const std::string& input, const PointCloud& cloud, ExtractOptions opt,
                                  const CommonOptions& common, bool progress);

}  // namespace featline::tools
