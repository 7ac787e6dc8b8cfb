include(GoogleTest)

# One executable per stage; test data paths reach the tests as definitions.
function(featline_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE featline::feature featline_testing GTest::gtest_main featline_warnings)
  target_compile_definitions(${name} PRIVATE
    FEATLINE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    FEATLINE_DATA="${PROJECT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endfunction()

featline_add_test(test_io)
featline_add_test(test_neighbor_graph)
featline_add_test(test_penalties)
featline_add_test(test_spanning_graph)
featline_add_test(test_pruning)
featline_add_test(test_patterns)
featline_add_test(test_end_to_end)
featline_add_test(test_splines)
featline_add_test(test_wedges)
featline_add_test(test_patches)
featline_add_test(test_corners)
featline_add_test(test_refine)
featline_add_test(test_recovery)
featline_add_test(test_delaunay)
featline_add_test(test_mesh_check)
target_link_libraries(test_mesh_check PRIVATE featline::mesher)
featline_add_test(test_crease_graph)
target_link_libraries(test_crease_graph PRIVATE featline::mesher)
featline_add_test(test_mesher)
target_link_libraries(test_mesher PRIVATE featline::mesher)
featline_add_test(test_feature_lines)
target_link_libraries(test_feature_lines PRIVATE featline::mesher)
featline_add_test(test_mesh_metrics)

if(TARGET featline)
  add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:featline>
    ${CMAKE_CURRENT_SOURCE_DIR}/data ${PROJECT_SOURCE_DIR}/data)
endif()
add_test(NAME package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/test_package.sh ${PROJECT_BINARY_DIR}
  ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(package PROPERTIES LABELS slow TIMEOUT 300)
