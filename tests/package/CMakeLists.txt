# A project that consumes an installed featline through find_package.
cmake_minimum_required(VERSION 3.20)
project(featline_consumer CXX)
find_package(featline 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE featline::feature featline::mesher featline::render)
