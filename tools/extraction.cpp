// Feature extraction as the subcommands run it (extraction.h).

#include "extraction.h"

#include <chrono>
#include <iostream>

#include "cli_util.h"

namespace featline::tools {

FeatureResult extract_for_command(const std::string& input, const PointCloud& cloud, ExtractOptions opt,
                                  const CommonOptions& common, bool progress) {
  if (common.threads > 0) opt.threads = common.threads;  // else OpenMP's default
  if (progress) opt.progress = [](const std::string& stage) { std::cerr << "featline: " << stage << "...\n"; };
  try {
    return extract_features(cloud, opt);
  } catch (const DelaunayError& e) {
    throw IoError(input + ": Delaunay graph failed: " + e.what());
  }
}

CommandInput read_and_extract(const std::string& input, const std::string& format, bool drop_invalid,
                              const std::string& graph, const CommonOptions& common) {
  ExtractOptions opt;
  opt.graph = graph == "delaunay" ? GraphKind::Delaunay : GraphKind::Knn;
  CommandInput in;
  const auto t_read = std::chrono::steady_clock::now();
  in.cloud = read_input(input, format, drop_invalid, common, static_cast<std::size_t>(opt.k) + 1,
                        "need more than k = " + std::to_string(opt.k), &in.dropped_invalid);
  in.read_ms = ms_since(t_read);
  in.progress = !common.quiet && in.cloud.size() >= kProgressPoints;
  const auto t_extract = std::chrono::steady_clock::now();
  in.features = extract_for_command(input, in.cloud, opt, common, in.progress);
  in.extract_ms = ms_since(t_extract);
  return in;
}

}  // namespace featline::tools
