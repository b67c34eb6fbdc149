# springbok::firmware_app: the leg computer's I/O edge (docs/firmware.md): the MIT drive
# codec and candump format (sim/ links these too), the bus transports, the config, the
# loop's core and its tier-2 supervisor, the run logs; and the firmware_app binary.
find_package(SocketCAN REQUIRED)
find_package(Threads REQUIRED)
add_library(springbok_firmware_app
  src/mit_codec.cpp
  src/can_frame.cpp
  src/loopback_transport.cpp
  src/socketcand.cpp
  src/socketcan_transport.cpp
  src/firmware_config.cpp
  src/supervisor.cpp
  src/controller.cpp
  src/run_log.cpp
  src/startup.cpp
  src/realtime.cpp
  src/replay.cpp)
add_library(springbok::firmware_app ALIAS springbok_firmware_app)
target_include_directories(springbok_firmware_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                         ${CMAKE_SOURCE_DIR}/fsm/include)
target_link_libraries(springbok_firmware_app PUBLIC springbok::model Threads::Threads PRIVATE SocketCAN::socketcan)

# The program (needs the executive).
if(TARGET springbok::fsm)
  add_executable(firmware_app tools/firmware_app_main.cpp)
  target_link_libraries(firmware_app PRIVATE springbok::firmware_app springbok::fsm springbok::cli)
endif()
