# Finds the header-only nanoflann (Debian's libnanoflann-dev ships no CMake
# config) and provides the imported target nanoflann::nanoflann.
find_path(nanoflann_INCLUDE_DIR nanoflann.hpp)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(nanoflann REQUIRED_VARS nanoflann_INCLUDE_DIR)
if(nanoflann_FOUND AND NOT TARGET nanoflann::nanoflann)
  add_library(nanoflann::nanoflann INTERFACE IMPORTED)
  set_target_properties(nanoflann::nanoflann PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${nanoflann_INCLUDE_DIR}")
endif()
mark_as_advanced(nanoflann_INCLUDE_DIR)
