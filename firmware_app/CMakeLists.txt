# springbok::firmware_app: the leg computer's I/O edge. For now the drive protocol
# codec and the candump log format (sim/ links the codec too).
add_library(springbok_firmware_app src/mit_codec.cpp src/can_frame.cpp)
add_library(springbok::firmware_app ALIAS springbok_firmware_app)
target_include_directories(springbok_firmware_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
