# The estimators: the observer's algebra on model/, and every estimator against the
# simulator's truth with its sensor noise on (touchdown / lift-off delays, false
# detections, base height, apex, energy meter).
springbok_add_gtest(estimation_tests
  SOURCES observer_test.cpp energy_meter_test.cpp
  LIBS springbok::estimation springbok::model)
if(TARGET springbok::sim)  # not in firmware-only builds
  springbok_add_gtest(estimation_sim_tests
    SOURCES estimation_sim_test.cpp
    LIBS springbok_executive_sim)
  # The energy meter against the battery ledger on the cyclic jump test (both landings).
  springbok_add_gtest(energy_meter_cyclic_tests
    SOURCES energy_meter_cyclic_test.cpp
    LIBS springbok::sim springbok::fsm springbok::trajectories)
endif()
