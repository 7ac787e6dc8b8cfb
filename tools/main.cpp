// featline: feature extraction from point clouds (Gumhold, Wang, MacLeod 2001).

#include <malloc.h>

#include <iostream>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "featline/types.h"

int main(int argc, char** argv) {
  using namespace featline::tools;
  // Keep freed memory for reuse instead of returning every large block to
  // the kernel: the stages allocate and free arrays of N elements in turn,
  // and fresh pages are costly on virtual machines (the timings are in
  // docs/benchmarks.md).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  CLI::App app{"featline: crease, border and corner features of point clouds"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "featline 0.1.0");
  CommonOptions common;

  Runner run;
  CLI::App* extract = app.add_subcommand("extract", "detect crease, border and corner patterns");
  extract->add_flag("-q,--quiet", common.quiet, "no progress or summary output");
  extract->add_option("--threads", common.threads, "worker threads (0: all cores); outputs do not depend on it")
      ->check(non_negative());
  const Runner run_extract = add_extract(*extract, common);
  extract->callback([&] { run = run_extract; });
  CLI::App* triangulate =
      app.add_subcommand("triangulate", "the Delaunay-filtered triangles of a cloud as a mesh (a rough scan mesh)");
  triangulate->add_flag("-q,--quiet", common.quiet, "no summary output");
  triangulate->add_option("--threads", common.threads, "worker threads (0: all cores); outputs do not depend on it")
      ->check(non_negative());
  const Runner run_triangulate = add_triangulate(*triangulate, common);
  triangulate->callback([&] { run = run_triangulate; });
  CLI::App* mesh = app.add_subcommand("mesh", "a triangle mesh of a cloud that keeps its creases and borders");
  mesh->add_flag("-q,--quiet", common.quiet, "no progress or summary output; mesh problems in one line");
  mesh->add_option("--threads", common.threads, "worker threads (0: all cores); outputs do not depend on it")
      ->check(non_negative());
  const Runner run_mesh = add_mesh(*mesh, common);
  mesh->callback([&] { run = run_mesh; });
  CLI::App* enrich = app.add_subcommand("enrich", "the cloud with new points on its feature lines and beside them");
  enrich->add_flag("-q,--quiet", common.quiet, "no progress or summary output");
  enrich->add_option("--threads", common.threads, "worker threads (0: all cores); outputs do not depend on it")
      ->check(non_negative());
  const Runner run_enrich = add_enrich(*enrich, common);
  enrich->callback([&] { run = run_enrich; });
  CLI::App* render = app.add_subcommand("render", "a PNG picture of a cloud or a mesh with its feature lines");
  render->add_flag("-q,--quiet", common.quiet, "no progress or summary output");
  render->add_option("--threads", common.threads, "worker threads (0: all cores); the picture does not depend on it")
      ->check(non_negative());
  const Runner run_render = add_render(*render, common);
  render->callback([&] { run = run_render; });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return parse_error_exit(app, e, kUsage);
  }
  // Every error is one line "featline: error: ..." on stderr.
  try {
    return run();
  } catch (const featline::IoError& e) {
    print_error(e.what());
    return kBadInput;
  } catch (const std::invalid_argument& e) {
    print_error(e.what());
    return kUsage;
  } catch (const std::exception& e) {
    print_error(std::string("internal: ") + e.what());
    return kFailure;
  }
}
