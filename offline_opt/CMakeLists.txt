# springbok::offline_opt: the SQP solver (src/sqp), the trajectory optimisations and
# the impact-ratio map. Sources are picked up per sub-folder so that each piece of
# the optimiser lives beside its own headers.
file(GLOB_RECURSE SPRINGBOK_OFFLINE_OPT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(springbok_offline_opt ${SPRINGBOK_OFFLINE_OPT_SOURCES})
add_library(springbok::offline_opt ALIAS springbok_offline_opt)
target_include_directories(springbok_offline_opt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_offline_opt PUBLIC springbok::model Eigen3::Eigen Ipopt::Ipopt nlohmann_json::nlohmann_json)

add_executable(offline_opt tools/offline_opt_main.cpp tools/impact_map_command.cpp tools/takeoff_command.cpp tools/landing_command.cpp
  tools/calibrate_friction_command.cpp)
target_link_libraries(offline_opt PRIVATE springbok::offline_opt springbok::cli)
