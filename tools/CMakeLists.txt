add_executable(featline main.cpp input.cpp extract.cpp triangulate.cpp mesh.cpp enrich.cpp render.cpp extraction.cpp)
target_include_directories(featline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(featline PRIVATE featline::feature featline_internal featline::mesher featline::render OpenMP::OpenMP_CXX CLI11::CLI11 nlohmann_json::nlohmann_json featline_warnings)
install(TARGETS featline RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
