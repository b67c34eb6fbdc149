# Finds Debian's coinor-libipopt-dev through its pkg-config file; defines Ipopt::Ipopt.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT_PC QUIET IMPORTED_TARGET ipopt)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Ipopt REQUIRED_VARS IPOPT_PC_FOUND VERSION_VAR IPOPT_PC_VERSION)
if(Ipopt_FOUND AND NOT TARGET Ipopt::Ipopt)
  add_library(Ipopt::Ipopt INTERFACE IMPORTED)
  target_link_libraries(Ipopt::Ipopt INTERFACE PkgConfig::IPOPT_PC)
endif()
