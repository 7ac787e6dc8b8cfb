add_library(feature
  src/check.cpp
  src/io/text.cpp
  src/io/point_readers.cpp
  src/io/ply_reader.cpp
  src/io/mesh_io.cpp
  src/io/feature_writers.cpp
  src/io/atomic_output.cpp
  src/geometry/kdtree.cpp
  src/geometry/morton.cpp
  src/detect/neighbor_graph.cpp
  src/detect/sheets.cpp
  src/detect/delaunay_qhull.cpp
  src/detect/delaunay_gabriel.cpp
  src/detect/delaunay_filters.cpp
  src/detect/delaunay_graph.cpp
  src/detect/density.cpp
  src/detect/neighborhoods.cpp
  src/detect/penalties.cpp
  src/detect/normals.cpp
  src/detect/normal_jumps.cpp
  src/detect/edge_weights.cpp
  src/detect/spanning_graph.cpp
  src/detect/pruning.cpp
  src/detect/patterns.cpp
  src/detect/fillets.cpp
  src/detect/noise.cpp
  src/extract.cpp
  src/geometry/plane.cpp
  src/geometry/consensus.cpp
  src/geometry/quadratic_patch.cpp
  src/recover/splines.cpp
  src/recover/wedges.cpp
  src/recover/corners.cpp
  src/recover/refine.cpp
  src/recover/line_smoothing.cpp
  src/recover/mixture.cpp
  src/recover/neighborhoods.cpp
  src/recover/junctions.cpp
  src/recover/junction_models.cpp
  src/recover/consensus_restart.cpp
  src/recover/wedge_fits.cpp
  src/recover/refinement.cpp
  src/recover/curved_sides.cpp
  src/recover/gather.cpp
  src/recover/smooth_lines.cpp
  src/recover/guard.cpp
  src/recover/recover.cpp
  src/feature_lines.cpp
  src/geometry/triangles.cpp
  src/enrich.cpp
)
add_library(featline::feature ALIAS feature)
set_target_properties(feature PROPERTIES OUTPUT_NAME featline_feature EXPORT_NAME feature
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(feature PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# The library's private headers (libfeature/src, included as "geometry/...",
# "detect/...", "recover/...", "io/..."): for the mesher, the renderer, the
# tool, the tests and the benchmarks of this tree; never installed.
add_library(featline_internal INTERFACE)
target_include_directories(featline_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(feature PUBLIC cxx_std_17)
target_link_libraries(feature
  PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:featline_internal> OpenMP::OpenMP_CXX $<BUILD_INTERFACE:nanoflann::nanoflann> OpenMeshCore Ceres::ceres Qhull::qhull_r $<BUILD_INTERFACE:featline_warnings>)

# Lets the compiler turn floating-point selects into vector code (the
# polar angles of Eq. (7)); no result changes, as nothing here reads the
# floating-point exception flags.
target_compile_options(feature PRIVATE -fno-trapping-math)

install(TARGETS feature EXPORT featlineTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/featline DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

include(CMakePackageConfigHelpers)
set(FEATLINE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/featline)
install(EXPORT featlineTargets NAMESPACE featline:: DESTINATION ${FEATLINE_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/featlineConfig.cmake.in
  ${PROJECT_BINARY_DIR}/featlineConfig.cmake INSTALL_DESTINATION ${FEATLINE_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/featlineConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/featlineConfig.cmake ${PROJECT_BINARY_DIR}/featlineConfigVersion.cmake
  DESTINATION ${FEATLINE_CMAKE_DIR})
