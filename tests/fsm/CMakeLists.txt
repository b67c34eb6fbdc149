# The executive's tests: the transition table exhaustively, config errors, machine logic
# on a synthetic table; and the executive in the simulator (cycles, missed replies,
# bit-identical replay, zero allocations per tick).
springbok_add_gtest(fsm_tests
  SOURCES transitions_test.cpp config_test.cpp machine_test.cpp
  LIBS springbok::fsm springbok::model)
if(TARGET springbok::sim)  # not in firmware-only builds
  add_library(springbok_executive_sim STATIC executive_sim.cpp)
  target_include_directories(springbok_executive_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(springbok_executive_sim PUBLIC springbok::fsm springbok::sim)
  springbok_add_gtest(fsm_sim_tests
    SOURCES executive_sim_test.cpp allocation_test.cpp park_sim_test.cpp
    LIBS springbok_executive_sim springbok_counting_allocator)
endif()
