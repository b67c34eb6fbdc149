springbok_add_gtest(sim_tests
  SOURCES sim_test_util.cpp free_fall_test.cpp energy_test.cpp contact_test.cpp mujoco_flight_test.cpp
          sensors_determinism_test.cpp events_test.cpp cli_test.cpp landing_cli_test.cpp
  LIBS springbok::sim springbok::trajectories springbok_test_support mujoco::mujoco nlohmann_json::nlohmann_json)
# The CLI tests run the real tool.
add_dependencies(sim_tests leg_sim)
target_compile_definitions(sim_tests PRIVATE LEG_SIM_EXE="$<TARGET_FILE:leg_sim>")
target_include_directories(sim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The simulated drives and the socketcand server of leg_sim serve (docs/sim.md, "serve").
springbok_add_gtest(sim_bus_tests SOURCES drive_emulation_test.cpp socketcand_server_test.cpp LIBS springbok::sim)
# The executive in the loop, the campaign, the friction calibration (docs/cyclic.md).
springbok_add_gtest(sim_cyclic_tests SOURCES sim_test_util.cpp sim_features_test.cpp cyclic_cli_test.cpp
  LIBS springbok::sim springbok_test_support nlohmann_json::nlohmann_json)
add_dependencies(sim_cyclic_tests leg_sim offline_opt)
target_compile_definitions(sim_cyclic_tests PRIVATE LEG_SIM_EXE="$<TARGET_FILE:leg_sim>" OFFLINE_OPT_EXE="$<TARGET_FILE:offline_opt>")
target_include_directories(sim_cyclic_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Campaign shards on GNU parallel (scripts/install-deps.sh installs it), merged: the
# single machine's summary JSON byte for byte.
find_program(SPRINGBOK_GNU_PARALLEL parallel REQUIRED)
add_test(NAME sim_campaign_shards_merge_to_the_single_run
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/campaign_shards_test.sh $<TARGET_FILE:leg_sim>
                 ${SPRINGBOK_GNU_PARALLEL} ${SPRINGBOK_CONFIG_DIR}/awesome_leg.yaml)
