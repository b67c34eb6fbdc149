# Test support: the MuJoCo reference leg (tests and benchmarks only).
add_library(springbok_test_support leg_mjcf.cpp)
target_include_directories(springbok_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(springbok_test_support PUBLIC springbok::model mujoco::mujoco)
