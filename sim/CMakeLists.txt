# springbok::sim: the event-exact SUNDIALS leg simulator (docs/sim.md) and leg_sim.
add_library(springbok_sim
  src/sim_config.cpp
  src/sensors.cpp
  src/leg_sim.cpp
  src/drive_model.cpp
  src/leg_dynamics.cpp
  src/cvode_integrator.cpp
  src/arkode_integrator.cpp
  src/run_loop.cpp
  src/contact_events.cpp
  src/csv_log.cpp
  src/drop.cpp
  src/excite.cpp
  src/executive_controller.cpp
  src/cyclic.cpp
  src/drive_emulation.cpp
  src/socketcand_server.cpp)
add_library(springbok::sim ALIAS springbok_sim)
target_include_directories(springbok_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_sim
  PUBLIC springbok::model springbok::firmware_app springbok::fsm
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunnonlinsolfixedpoint_shared)

add_executable(leg_sim tools/leg_sim_main.cpp tools/tool_common.cpp tools/drop_command.cpp tools/replay_command.cpp
  tools/serve_command.cpp
  tools/excite_command.cpp
  tools/executive_common.cpp
  tools/cyclic_command.cpp
  tools/campaign_command.cpp)
target_link_libraries(leg_sim PRIVATE springbok::sim springbok::trajectories springbok::cli nlohmann_json::nlohmann_json)
target_compile_definitions(leg_sim PRIVATE SPRINGBOK_DEFAULT_SIM_CONFIG="${SPRINGBOK_CONFIG_DIR}/sim.yaml"
  SPRINGBOK_DEFAULT_EXECUTIVE_CONFIG="${SPRINGBOK_CONFIG_DIR}/executive.yaml")
