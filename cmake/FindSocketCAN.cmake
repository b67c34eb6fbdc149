# Finds Debian's libsocketcan-dev through its pkg-config file; defines SocketCAN::socketcan.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SOCKETCAN_PC QUIET IMPORTED_TARGET libsocketcan)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SocketCAN REQUIRED_VARS SOCKETCAN_PC_FOUND VERSION_VAR SOCKETCAN_PC_VERSION)
if(SocketCAN_FOUND AND NOT TARGET SocketCAN::socketcan)
  add_library(SocketCAN::socketcan INTERFACE IMPORTED)
  target_link_libraries(SocketCAN::socketcan INTERFACE PkgConfig::SOCKETCAN_PC)
endif()
