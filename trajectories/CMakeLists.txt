# springbok::trajectories: the compiled tables (generated/, committed) and their
# run-time accessors and checks. No optimiser needed to build it.
file(GLOB SPRINGBOK_GENERATED_TABLES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/generated/*.cpp)
add_library(springbok_trajectories src/thrust_table.cpp src/stance_placement.cpp ${SPRINGBOK_GENERATED_TABLES})
add_library(springbok::trajectories ALIAS springbok_trajectories)
target_include_directories(springbok_trajectories PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The pairing check (stance_placement) takes the tip x from model/'s kinematics.
target_link_libraries(springbok_trajectories PUBLIC springbok::model)
