# One test executable per area; each area's folder is added when it exists.
function(springbok_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SPRINGBOK_CONFIG_DIR="${SPRINGBOK_CONFIG_DIR}"
                                             SPRINGBOK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

add_subdirectory(support)  # the counting allocator in every tree, the MuJoCo leg outside the firmware-only one

set(SPRINGBOK_TEST_AREAS model cli sqp offline_opt sim trajectories estimation fsm firmware_app fuzz)
if(SPRINGBOK_FIRMWARE_ONLY)  # the leg computer's libraries only (and the arm64 checks)
  set(SPRINGBOK_TEST_AREAS model trajectories estimation fsm firmware_app fuzz deploy)
endif()
foreach(area IN LISTS SPRINGBOK_TEST_AREAS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt AND NOT area IN_LIST SPRINGBOK_EXCLUDE)
    add_subdirectory(${area})
  endif()
endforeach()
# End to end: the firmware_app binary against leg_sim serve over socketcand (tests/e2e/).
if(NOT SPRINGBOK_FIRMWARE_ONLY AND NOT "e2e" IN_LIST SPRINGBOK_EXCLUDE)
  add_subdirectory(e2e)
endif()
