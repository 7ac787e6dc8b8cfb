# libFuzzer targets (FEATLINE_FUZZ, clang only): one per point reader, one
# for the mesh reader, one for extract_features and one for the mesher. They link feature_fuzz, the library built again with
# coverage for the fuzzer (-fsanitize=fuzzer-no-link), which would make the
# test suite about 4 times slower if featline::feature had it.
# scripts/sanitize adds ASan and UBSan to everything through CMAKE_CXX_FLAGS.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FEATLINE_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()

# `target`_fuzz: the library `target` built again with coverage; a link to
# the feature library goes to feature_fuzz instead.
function(featline_fuzz_copy target)
  get_target_property(dir ${target} SOURCE_DIR)
  get_target_property(sources ${target} SOURCES)
  list(TRANSFORM sources REPLACE "^([^/].*)$" "${dir}/\\1")
  add_library(${target}_fuzz STATIC ${sources})
  foreach(prop INCLUDE_DIRECTORIES INTERFACE_INCLUDE_DIRECTORIES COMPILE_DEFINITIONS INTERFACE_COMPILE_DEFINITIONS
               COMPILE_OPTIONS COMPILE_FEATURES INTERFACE_COMPILE_FEATURES LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(value ${target} ${prop})
    if(value)
      list(TRANSFORM value REPLACE "^feature$" "feature_fuzz")
      set_property(TARGET ${target}_fuzz PROPERTY ${prop} "${value}")
    endif()
  endforeach()
  target_compile_options(${target}_fuzz PRIVATE -fsanitize=fuzzer-no-link
    -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignorelist.txt)
endfunction()
featline_fuzz_copy(feature)
featline_fuzz_copy(mesher)

# Each target with the libraries it exercises.
set(FEATLINE_FUZZ_TARGETS fuzz_ply_ascii fuzz_ply_binary fuzz_off fuzz_obj fuzz_xyz fuzz_extract fuzz_mesh_reader
  fuzz_mesher)
foreach(name ${FEATLINE_FUZZ_TARGETS})
  add_executable(${name} ${name}.cpp)
  if(name STREQUAL "fuzz_mesher")
    target_link_libraries(${name} PRIVATE mesher_fuzz)
  endif()
  target_link_libraries(${name} PRIVATE feature_fuzz featline_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  # Every corpus file once, no fuzzing: the seeds and past crashes stay fixed.
  add_test(NAME ${name}_corpus COMMAND ${name} -runs=0 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/
    ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(${name}_corpus PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()
