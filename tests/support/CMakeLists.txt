# Seeded shape generators and quality metrics shared by tests and benchmarks.
add_library(featline_testing STATIC shapes.cpp metrics.cpp)
target_include_directories(featline_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(featline_testing PUBLIC featline::feature featline_internal PRIVATE featline_warnings)

# Mesh quality against the true surfaces (mesh_metrics.h), for test_mesh_metrics and bench_mesh.
target_sources(featline_testing PRIVATE mesh_metrics.cpp)
target_link_libraries(featline_testing PUBLIC featline::mesher PRIVATE OpenMP::OpenMP_CXX)

# A jittered cube cloud for the command-line tests (tests/cli), the same on every platform.
add_executable(jittered_cube jittered_cube.cpp)
target_link_libraries(jittered_cube PRIVATE featline_testing featline_warnings)
