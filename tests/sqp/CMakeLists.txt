springbok_add_gtest(sqp_tests
  SOURCES hs_test.cpp ocp_test.cpp qp_test.cpp derivatives_test.cpp bad_input_test.cpp allocation_test.cpp
          takeoff_refined_test.cpp riccati_shapes_test.cpp globalisation_test.cpp interior_point_test.cpp
  LIBS springbok::offline_opt springbok::solver_ipopt springbok::problem_suite springbok_counting_allocator springbok_test_support)
