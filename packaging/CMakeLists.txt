# springbok-firmware, the leg computer's Debian package (make package, make
# package-arm64; README.Debian is the bring-up): firmware_app, the default configs
# under /etc/springbok/ (conffiles), the systemd unit, written by CPack's DEB generator.
if(NOT TARGET firmware_app)
  message(STATUS "packaging: no firmware_app target (fsm/ not built?): no package")
  return()
endif()

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(SPRINGBOK_DEB_ARCH arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(SPRINGBOK_DEB_ARCH amd64)
else()
  message(FATAL_ERROR "packaging: no Debian architecture for CMAKE_SYSTEM_PROCESSOR ${CMAKE_SYSTEM_PROCESSOR}")
endif()

# The board's firmware.yaml: the repository's, with the two keys a leg computer needs
# changed (README.Debian says which); refused if either key is no longer where it was.
file(READ ${SPRINGBOK_CONFIG_DIR}/firmware.yaml firmware_yaml)
foreach(edit "  transport: socketcand |  transport: socketcan  "
             "  dir: ../out/firmware_logs|  dir: /var/log/springbok")
  string(REPLACE "|" ";" edit "${edit}")
  list(GET edit 0 from)
  list(GET edit 1 to)
  string(FIND "${firmware_yaml}" "${from}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "packaging: config/firmware.yaml has no '${from}' any more: update packaging/CMakeLists.txt")
  endif()
  string(REPLACE "${from}" "${to}" firmware_yaml "${firmware_yaml}")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/etc/firmware.yaml "${firmware_yaml}")
# Beside it the files it names (paths are relative to it), as on the board.
configure_file(${SPRINGBOK_CONFIG_DIR}/awesome_leg.yaml ${CMAKE_CURRENT_BINARY_DIR}/etc/awesome_leg.yaml COPYONLY)
configure_file(${SPRINGBOK_CONFIG_DIR}/executive.yaml ${CMAKE_CURRENT_BINARY_DIR}/etc/executive.yaml COPYONLY)

# A native Debian package's docs: changelog, copyright and a manual page.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/doc)
foreach(page changelog firmware_app.1)
  execute_process(COMMAND gzip -9 -n -c ${CMAKE_CURRENT_SOURCE_DIR}/${page}
                  OUTPUT_FILE ${CMAKE_CURRENT_BINARY_DIR}/doc/${page}.gz COMMAND_ERROR_IS_FATAL ANY)
endforeach()

set(doc share/doc/springbok-firmware)
install(TARGETS firmware_app RUNTIME DESTINATION bin)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/etc/firmware.yaml ${CMAKE_CURRENT_BINARY_DIR}/etc/awesome_leg.yaml
              ${CMAKE_CURRENT_BINARY_DIR}/etc/executive.yaml
        DESTINATION /etc/springbok PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
install(FILES default DESTINATION /etc/default RENAME springbok-firmware
        PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
install(FILES springbok-firmware.service DESTINATION /lib/systemd/system
        PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
install(FILES README.Debian copyright ${CMAKE_CURRENT_BINARY_DIR}/doc/changelog.gz DESTINATION ${doc}
        PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/doc/firmware_app.1.gz DESTINATION share/man/man1
        PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
install(FILES lintian-overrides DESTINATION share/lintian/overrides RENAME springbok-firmware
        PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)

# Files under /etc are the user's once installed: conffiles, kept across upgrades.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/control/conffiles
     "/etc/springbok/firmware.yaml\n/etc/springbok/awesome_leg.yaml\n/etc/springbok/executive.yaml\n"
     "/etc/default/springbok-firmware\n")

# The package's configs pass the firmware's own dry run (under qemu in the arm64 tree):
# a config key renamed in the repository fails here, not on the board.
if(SPRINGBOK_BUILD_TESTS)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/dry_run_logs)  # the service's LogsDirectory exists too
  add_test(NAME deploy_board_config_dry_run
           COMMAND firmware_app --config ${CMAKE_CURRENT_BINARY_DIR}/etc/firmware.yaml --dry-run
                   --log-dir ${CMAKE_CURRENT_BINARY_DIR}/dry_run_logs)
  set_tests_properties(deploy_board_config_dry_run PROPERTIES LABELS deploy
    PASS_REGULAR_EXPRESSION "bus +socketcan can0.*dry run: configs, tables and transport settings valid")
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME springbok-firmware)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${SPRINGBOK_DEB_ARCH})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # springbok-firmware_VERSION_ARCH.deb
set(SPRINGBOK_DEB_MAINTAINER "Springbok developers <springbok@example.org>" CACHE STRING "Maintainer field of the Debian package")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${SPRINGBOK_DEB_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "jump leg firmware: drives over CAN, jump executive at 1 kHz")
set(CPACK_PACKAGE_DESCRIPTION
    "The leg computer's program of Springbok, a torque-controlled 2-DOF jumping leg:\n"
    "it talks to the two drives over CAN (MIT protocol), runs the deterministic jump\n"
    "executive every millisecond with two tiers of safety, and logs every tick and\n"
    "frame for bit-exact replay. The service is never started on installation.")
string(REPLACE ";" "" CPACK_PACKAGE_DESCRIPTION "${CPACK_PACKAGE_DESCRIPTION}")
# Run-time libraries (libyaml-cpp0.7, libsocketcan2, libstdc++6, libc6) from the
# binary's NEEDED entries, for the target architecture (make sets DEB_HOST_ARCH).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm ${CMAKE_CURRENT_BINARY_DIR}/control/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_OUTPUT_FILE_PREFIX ${CMAKE_BINARY_DIR}/packages)
include(CPack)
