if(TARGET springbok_test_support)  # MuJoCo: not in the firmware-only (arm64) build
  springbok_add_gtest(model_tests
    SOURCES mujoco_crosscheck_test.cpp derivatives_test.cpp fast_derivatives_test.cpp autodiff_test.cpp dynamics_test.cpp impact_test.cpp actuator_battery_test.cpp
    LIBS springbok::model springbok_test_support)
endif()
springbok_add_gtest(config_tests SOURCES config_test.cpp LIBS springbok::model)
