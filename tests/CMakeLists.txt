include(GoogleTest)

# One executable per stage; test data paths reach the tests as definitions.
# featline_add_test(NAME [QUICK]): QUICK labels its tests `quick`, the fast
# part of the suite (ctest -L quick, scripts/test --quick: under 2 minutes);
# the tests on large clouds (detection, Delaunay, recovery, enrichment,
# mesher, hostile inputs, and the extract, mesh and enrich command parts) are not.
function(featline_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE featline::feature featline_testing GTest::gtest_main featline_warnings)
  target_compile_definitions(${name} PRIVATE
    FEATLINE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    FEATLINE_DATA="${PROJECT_SOURCE_DIR}/data")
  if("QUICK" IN_LIST ARGN)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS quick)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
  endif()
endfunction()

featline_add_test(test_io QUICK)
featline_add_test(test_neighbor_graph QUICK)
featline_add_test(test_sheets)
featline_add_test(test_shapes QUICK)
featline_add_test(test_border_depth)
featline_add_test(test_normal_jumps)
featline_add_test(test_penalties QUICK)
featline_add_test(test_spanning_graph QUICK)
featline_add_test(test_pruning QUICK)
featline_add_test(test_auto_tau)
featline_add_test(test_patterns QUICK)
featline_add_test(test_end_to_end)
featline_add_test(test_splines QUICK)
featline_add_test(test_line_smoothing QUICK)
featline_add_test(test_wedges QUICK)
featline_add_test(test_patches)
featline_add_test(test_corners QUICK)
featline_add_test(test_refine QUICK)
featline_add_test(test_recovery)
featline_add_test(test_recovery_guard)
featline_add_test(test_delaunay)
featline_add_test(test_mesh_check QUICK)
target_link_libraries(test_mesh_check PRIVATE featline::mesher)
featline_add_test(test_crease_graph QUICK)
target_link_libraries(test_crease_graph PRIVATE featline::mesher featline_mesher_internal)
featline_add_test(test_mesher)
target_link_libraries(test_mesher PRIVATE featline::mesher)
featline_add_test(test_feature_lines QUICK)
featline_add_test(test_mesh_metrics QUICK)
featline_add_test(test_enrich)
featline_add_test(test_hostile)
target_link_libraries(test_hostile PRIVATE featline::mesher)
featline_add_test(test_render QUICK)
target_link_libraries(test_render PRIVATE featline::render PNG::PNG)

# The featline command's contract, one test per part of cli/test_cli.sh.
if(TARGET featline)
  foreach(part errors extract triangulate mesh enrich render)
    add_test(NAME cli_${part} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh ${part} $<TARGET_FILE:featline>
      ${CMAKE_CURRENT_SOURCE_DIR}/data ${PROJECT_SOURCE_DIR}/data $<TARGET_FILE:jittered_cube>)
    set_tests_properties(cli_${part} PROPERTIES TIMEOUT 300)
    if(part MATCHES "^(errors|triangulate|render)$")
      set_tests_properties(cli_${part} PROPERTIES LABELS quick)
    endif()
  endforeach()
  # Its JSON and mesh outputs read back and checked by value.
  featline_add_test(test_cli_outputs QUICK)
  target_link_libraries(test_cli_outputs PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_cli_outputs PRIVATE FEATLINE_EXE="$<TARGET_FILE:featline>")
  add_dependencies(test_cli_outputs featline)
endif()
add_test(NAME package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/test_package.sh ${PROJECT_BINARY_DIR}
  ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(package PROPERTIES LABELS slow TIMEOUT 300)
