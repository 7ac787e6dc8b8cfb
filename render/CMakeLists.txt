add_library(render
  src/png.cpp
  src/raster.cpp
  src/shading.cpp
  src/view.cpp
)
add_library(featline::render ALIAS render)
set_target_properties(render PROPERTIES OUTPUT_NAME featline_render EXPORT_NAME render
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(render PUBLIC cxx_std_17)
target_link_libraries(render
  PUBLIC feature
  PRIVATE $<BUILD_INTERFACE:featline_internal> PNG::PNG OpenMP::OpenMP_CXX $<BUILD_INTERFACE:featline_warnings>)

install(TARGETS render EXPORT featlineTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/featline DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
