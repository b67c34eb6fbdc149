# The solver (solver/, no leg in it), its Ipopt reference (solver_ipopt/) and its test
# problems (problem_suite/, for tests and benchmarks only).
add_subdirectory(solver)
add_subdirectory(solver_ipopt)
if(SPRINGBOK_BUILD_TESTS OR SPRINGBOK_BUILD_BENCH)
  add_subdirectory(problem_suite)
endif()

# springbok::offline_opt: the leg's trajectory optimisations (take-off, landing) and
# the impact-ratio map, solved by springbok::solver (or Ipopt on request).
file(GLOB SPRINGBOK_OFFLINE_OPT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(springbok_offline_opt ${SPRINGBOK_OFFLINE_OPT_SOURCES})
add_library(springbok::offline_opt ALIAS springbok_offline_opt)
target_include_directories(springbok_offline_opt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_offline_opt PUBLIC springbok::model springbok::solver Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE springbok::solver_ipopt)

add_executable(offline_opt tools/offline_opt_main.cpp tools/impact_map_command.cpp tools/takeoff_command.cpp tools/landing_command.cpp
  tools/calibrate_friction_command.cpp)
target_link_libraries(offline_opt PRIVATE springbok::offline_opt springbok::cli)
