springbok_add_gtest(trajectories_tests SOURCES thrust_table_test.cpp landing_table_test.cpp LIBS springbok::trajectories springbok::model)
