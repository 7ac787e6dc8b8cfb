add_library(mesher
  src/chains.cpp
  src/check.cpp
  src/cover.cpp
  src/crease_graph.cpp
  src/front.cpp
  src/holes.cpp
  src/mesher.cpp
  src/repair.cpp
  src/surface.cpp
  src/walks.cpp
)
add_library(featline::mesher ALIAS mesher)
set_target_properties(mesher PROPERTIES OUTPUT_NAME featline_mesher EXPORT_NAME mesher
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(mesher PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(mesher PUBLIC cxx_std_17)
target_link_libraries(mesher
  PUBLIC feature OpenMeshCore
  PRIVATE $<BUILD_INTERFACE:featline_internal> OpenMP::OpenMP_CXX $<BUILD_INTERFACE:featline_warnings>)

# The mesher's private headers (src/), for its tests only: neither linked by
# the library's users nor installed.
add_library(featline_mesher_internal INTERFACE)
target_include_directories(featline_mesher_internal INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)

install(TARGETS mesher EXPORT featlineTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/featline DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
