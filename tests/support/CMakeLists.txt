# Test support.
# The counting global allocator of the "allocates nothing" tests and benchmarks (also in
# the firmware-only tree: the fsm and firmware_app tests use it). An object library, so
# the replacement operator new/delete and malloc hooks are always linked in.
add_library(springbok_counting_allocator OBJECT counting_allocator.cpp)
target_include_directories(springbok_counting_allocator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The MuJoCo reference leg (tests and benchmarks only).
if(NOT SPRINGBOK_FIRMWARE_ONLY)
  add_library(springbok_test_support leg_mjcf.cpp)
  target_include_directories(springbok_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(springbok_test_support PUBLIC springbok::model mujoco::mujoco)
endif()
if(COMMAND springbok_add_gtest)
  springbok_add_gtest(counting_allocator_tests SOURCES counting_allocator_test.cpp LIBS springbok_counting_allocator)
endif()

# A socketcand server for one client in a thread (the firmware_app transport and binary tests).
if(TARGET springbok::firmware_app)
  add_library(springbok_socketcand_server STATIC socketcand_server.cpp)
  target_include_directories(springbok_socketcand_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(springbok_socketcand_server PUBLIC springbok::firmware_app)  # and its Threads
endif()
