# Benchmarks (see bench/README.md). Plain executables: never registered
# with add_test, so ctest does not run them. Time them in Release builds.
add_executable(bench_extract bench_extract.cpp)
target_link_libraries(bench_extract PRIVATE featline::feature featline_testing featline_warnings)
target_compile_definitions(bench_extract PRIVATE
  FEATLINE_DATA="${PROJECT_SOURCE_DIR}/data"
  FEATLINE_BUILD_TYPE="$<IF:$<CONFIG:>,unset,$<CONFIG>>")

add_executable(sample_mesh sample_mesh.cpp)
target_link_libraries(sample_mesh PRIVATE featline::feature featline_testing featline_warnings)

add_executable(bench_recovery bench_recovery.cpp)
target_link_libraries(bench_recovery PRIVATE featline::feature featline_testing featline_warnings)
target_compile_definitions(bench_recovery PRIVATE FEATLINE_DATA="${PROJECT_SOURCE_DIR}/data")

add_executable(bench_graph bench_graph.cpp)
target_link_libraries(bench_graph PRIVATE featline::feature featline_testing featline_warnings)
target_compile_definitions(bench_graph PRIVATE FEATLINE_DATA="${PROJECT_SOURCE_DIR}/data")

add_executable(bench_mesh bench_mesh.cpp)
target_link_libraries(bench_mesh PRIVATE featline::feature featline::mesher featline_testing OpenMP::OpenMP_CXX
  featline_warnings)
target_compile_definitions(bench_mesh PRIVATE FEATLINE_DATA="${PROJECT_SOURCE_DIR}/data")

add_executable(bench_enrich bench_enrich.cpp)
target_link_libraries(bench_enrich PRIVATE featline::feature featline_testing OpenMP::OpenMP_CXX featline_warnings)
target_compile_definitions(bench_enrich PRIVATE FEATLINE_DATA="${PROJECT_SOURCE_DIR}/data")

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE featline::feature featline::render featline_testing OpenMP::OpenMP_CXX
  featline_warnings)
target_compile_definitions(bench_render PRIVATE FEATLINE_DATA="${PROJECT_SOURCE_DIR}/data")

# The yardstick of issue 24 (bench/run_eval.sh): detection and recovery on meshes and analytic shapes.
add_executable(eval eval.cpp)
target_link_libraries(eval PRIVATE featline::feature featline_internal featline_testing featline_warnings)
add_executable(diag_enrich diag_enrich.cpp)
target_link_libraries(diag_enrich PRIVATE featline::feature featline_internal featline_testing featline_warnings)
target_compile_definitions(diag_enrich PRIVATE FEATLINE_DATA="${PROJECT_SOURCE_DIR}/data")

# Coverage of a cloud by a mesh (bench/run_scans.sh, issue 25).
add_executable(scan_stats scan_stats.cpp)
target_link_libraries(scan_stats PRIVATE featline::feature featline_internal featline::mesher featline_testing
  nlohmann_json::nlohmann_json featline_warnings)

# The peers of featline mesh in bench/run_scans.sh: CGAL's advancing front and Poisson. Only when CGAL is
# installed (Debian's libcgal-dev; bench/run_scans.sh --peers installs it): never a dependency of the library.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(peer_mesh peer_mesh.cpp)
  target_link_libraries(peer_mesh PRIVATE featline::feature CGAL::CGAL)
endif()
