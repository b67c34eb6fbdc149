springbok_add_gtest(offline_opt_tests
  SOURCES impact_map_test.cpp takeoff_test.cpp takeoff_sqp_test.cpp takeoff_family_test.cpp landing_test.cpp
          ocp_evaluation_test.cpp stage_derivatives_test.cpp
  LIBS springbok::offline_opt springbok::solver_ipopt springbok::problem_suite springbok::trajectories springbok_test_support)
target_compile_definitions(offline_opt_tests PRIVATE OFFLINE_OPT_BINARY="$<TARGET_FILE:offline_opt>")
add_dependencies(offline_opt_tests offline_opt)
