# yaml-cpp for a Debian multiarch cross-build where only the target's run-time library
# (libyaml-cpp0.7:<arch>) is installed: see aarch64-linux-gnu.cmake for why. Defines
# the same imported target, `yaml-cpp`, as Debian's own package config.
find_path(YAML_CPP_INCLUDE_DIR yaml-cpp/yaml.h)
find_library(YAML_CPP_LIBRARY NAMES libyaml-cpp.so.0.7 yaml-cpp)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(yaml-cpp REQUIRED_VARS YAML_CPP_LIBRARY YAML_CPP_INCLUDE_DIR
  REASON_FAILURE_MESSAGE "install libyaml-cpp0.7:${CMAKE_LIBRARY_ARCHITECTURE} and libyaml-cpp-dev (scripts/install-deps.sh)")
if(yaml-cpp_FOUND AND NOT TARGET yaml-cpp)
  add_library(yaml-cpp SHARED IMPORTED)
  set_target_properties(yaml-cpp PROPERTIES
    IMPORTED_LOCATION ${YAML_CPP_LIBRARY}
    IMPORTED_SONAME libyaml-cpp.so.0.7
    INTERFACE_INCLUDE_DIRECTORIES ${YAML_CPP_INCLUDE_DIR})
endif()
