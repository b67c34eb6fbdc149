add_executable(model_bench model_bench.cpp)
target_link_libraries(model_bench PRIVATE springbok::model springbok_test_support benchmark::benchmark)
target_compile_definitions(model_bench PRIVATE SPRINGBOK_CONFIG_DIR="${SPRINGBOK_CONFIG_DIR}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sqp_bench.cpp)
  add_executable(sqp_bench sqp_bench.cpp)
  target_link_libraries(sqp_bench PRIVATE springbok::offline_opt springbok::solver_ipopt springbok::problem_suite springbok::cli CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_definitions(sqp_bench PRIVATE SPRINGBOK_CONFIG_DIR="${SPRINGBOK_CONFIG_DIR}")
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim_bench.cpp AND TARGET springbok::sim)
  add_executable(sim_bench sim_bench.cpp)
  target_link_libraries(sim_bench PRIVATE springbok::sim springbok::trajectories springbok_test_support mujoco::mujoco
    nlohmann_json::nlohmann_json)
  target_compile_definitions(sim_bench PRIVATE SPRINGBOK_CONFIG_DIR="${SPRINGBOK_CONFIG_DIR}")
endif()

# The executive's tick over a recorded jump (the simulator records it; the harness is
# the fsm tests' one).
if(TARGET springbok::sim AND TARGET springbok::fsm)
  add_executable(executive_bench executive_bench.cpp ${CMAKE_SOURCE_DIR}/tests/fsm/executive_sim.cpp)
  target_include_directories(executive_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/fsm)
  target_link_libraries(executive_bench PRIVATE springbok::fsm springbok::sim springbok_counting_allocator benchmark::benchmark)
  target_compile_definitions(executive_bench PRIVATE SPRINGBOK_CONFIG_DIR="${SPRINGBOK_CONFIG_DIR}")
endif()
