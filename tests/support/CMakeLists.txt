# Seeded shape generators and quality metrics shared by tests and benchmarks.
add_library(featline_testing STATIC shapes.cpp metrics.cpp)
target_include_directories(featline_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(featline_testing PUBLIC featline::feature PRIVATE featline_warnings)
