add_executable(model_bench model_bench.cpp)
target_link_libraries(model_bench PRIVATE springbok::model springbok_test_support benchmark::benchmark)
target_compile_definitions(model_bench PRIVATE SPRINGBOK_CONFIG_DIR="${SPRINGBOK_CONFIG_DIR}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sqp_bench.cpp)
  add_executable(sqp_bench sqp_bench.cpp)
  target_link_libraries(sqp_bench PRIVATE springbok::offline_opt CLI11::CLI11 nlohmann_json::nlohmann_json)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim_bench.cpp AND TARGET springbok::sim)
  add_executable(sim_bench sim_bench.cpp)
  target_link_libraries(sim_bench PRIVATE springbok::sim springbok_test_support mujoco::mujoco benchmark::benchmark)
endif()
