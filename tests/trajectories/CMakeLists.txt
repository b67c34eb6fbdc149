springbok_add_gtest(trajectories_tests SOURCES thrust_table_test.cpp landing_table_test.cpp LIBS springbok::trajectories springbok::model)
# The foot-placement pairing check, with the counting allocator (its run-time variant allocates nothing).
springbok_add_gtest(stance_placement_tests SOURCES stance_placement_test.cpp
  LIBS springbok::trajectories springbok::model springbok_counting_allocator)
# The shipped thrust table played through the simulator's drive emulation (leg_sim
# replay --check): the apex within 5 % of the plan, no slip before the lift-off tick and no
# drive over its current limit.
if(TARGET leg_sim)
  add_test(NAME thrust_table_replay_max_height
           COMMAND leg_sim replay --config ${SPRINGBOK_CONFIG_DIR}/awesome_leg.yaml --table max_height --check)
endif()
# The landing table dropped in the simulator (not in the firmware-only tree: no simulator there).
if(TARGET springbok::sim)
  springbok_add_gtest(landing_sim_tests SOURCES landing_sim_test.cpp LIBS springbok::sim springbok::trajectories springbok::model)
endif()
