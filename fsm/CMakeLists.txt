# springbok::fsm: the jump executive (phase machine, safety checks, the 1 kHz tick).
# Run-time rules: no allocation after construction, no clock, no I/O (docs/executive.md).
add_library(springbok_fsm src/executive_config.cpp src/transitions.cpp src/executive.cpp src/park.cpp)
add_library(springbok::fsm ALIAS springbok_fsm)
target_include_directories(springbok_fsm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_fsm PUBLIC springbok::estimation springbok::trajectories springbok::model)
