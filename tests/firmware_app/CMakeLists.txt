springbok_add_gtest(firmware_app_tests
  SOURCES mit_codec_test.cpp controller_test.cpp startup_log_test.cpp transport_test.cpp config_test.cpp fuzz_test.cpp allocation_test.cpp
  LIBS springbok::firmware_app springbok::fsm springbok_counting_allocator springbok_socketcand_server)

# The binary's command line (exit codes and messages, docs/firmware.md).
if(TARGET firmware_app)
  set(check ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake)
  # Under a cross build the binary runs through the emulator (qemu), like ctest's own tests.
  if(CMAKE_CROSSCOMPILING)
    set(bin "${CMAKE_CROSSCOMPILING_EMULATOR};$<TARGET_FILE:firmware_app>")
  else()
    set(bin $<TARGET_FILE:firmware_app>)
  endif()
  add_test(NAME firmware_app_cli_help
           COMMAND ${CMAKE_COMMAND} "-DBIN=${bin}" "-DARGS=--help" -DEXPECT_RC=0 "-DEXPECT_OUT=socketcand:HOST:PORT:BUS" -P ${check})
  add_test(NAME firmware_app_cli_dry_run
           COMMAND ${CMAKE_COMMAND} "-DBIN=${bin}" "-DARGS=--config;${SPRINGBOK_CONFIG_DIR}/firmware.yaml;--dry-run;--log-dir;${CMAKE_CURRENT_BINARY_DIR}"
                   -DEXPECT_RC=0 "-DEXPECT_OUT=dry run: configs, tables and transport settings valid" -P ${check})
  # The committed config with an unknown key appended: refused naming file, line, key.
  add_test(NAME firmware_app_cli_unknown_key
           COMMAND ${CMAKE_COMMAND} "-DBIN=${bin}" "-DARGS=--config;${CMAKE_CURRENT_BINARY_DIR}/firmware_bad.yaml;--dry-run"
                   -DCONFIG=${SPRINGBOK_CONFIG_DIR}/firmware.yaml -DCOPY=${CMAKE_CURRENT_BINARY_DIR}/firmware_bad.yaml
                   "-DAPPEND_TO_CONFIG=bogus_key: 1" -DEXPECT_RC=2
                   "-DEXPECT_OUT=firmware_bad.yaml:[0-9]+:1: bogus_key: unknown key" -P ${check})
  # A one-sided and an oversized torque range: the dry run refuses both naming the key.
  add_test(NAME firmware_app_cli_one_sided_torque_range
           COMMAND ${CMAKE_COMMAND} "-DBIN=${bin}" "-DARGS=--config;${CMAKE_CURRENT_BINARY_DIR}/firmware_one_sided.yaml;--dry-run"
                   -DCONFIG=${SPRINGBOK_CONFIG_DIR}/firmware.yaml -DCOPY=${CMAKE_CURRENT_BINARY_DIR}/firmware_one_sided.yaml
                   "-DREPLACE_FROM=torque_nm: [-112.5, 112.5]" "-DREPLACE_TO=torque_nm: [-112.5, 1e308]" -DEXPECT_RC=2
                   "-DEXPECT_OUT=firmware_one_sided.yaml:[0-9]+:[0-9]+: drives.hip.ranges.torque_nm: expected .-max, max." -P ${check})
  add_test(NAME firmware_app_cli_oversized_torque_range
           COMMAND ${CMAKE_COMMAND} "-DBIN=${bin}" "-DARGS=--config;${CMAKE_CURRENT_BINARY_DIR}/firmware_oversized.yaml;--dry-run"
                   -DCONFIG=${SPRINGBOK_CONFIG_DIR}/firmware.yaml -DCOPY=${CMAKE_CURRENT_BINARY_DIR}/firmware_oversized.yaml
                   "-DREPLACE_FROM=torque_nm: [-112.5, 112.5]" "-DREPLACE_TO=torque_nm: [-11250, 11250]" -DEXPECT_RC=2
                   "-DEXPECT_OUT=firmware_oversized.yaml:[0-9]+:[0-9]+: drives.hip.ranges.torque_nm: expected .-max, max. with max <= 1000 Nm" -P ${check})
  add_test(NAME firmware_app_cli_bad_transport
           COMMAND ${CMAKE_COMMAND} "-DBIN=${bin}" "-DARGS=--config;${SPRINGBOK_CONFIG_DIR}/firmware.yaml;--dry-run;--transport;socketcand:nohost"
                   -DEXPECT_RC=2 "-DEXPECT_OUT=--transport: expected socketcan:IFACE, socketcand:HOST:PORT:BUS or loopback" -P ${check})
  add_test(NAME firmware_app_cli_no_config
           COMMAND ${CMAKE_COMMAND} "-DBIN=${bin}" "-DARGS=--dry-run" -DEXPECT_RC=2 "-DEXPECT_OUT=--config is required" -P ${check})
  add_test(NAME firmware_app_cli_replay_missing
           COMMAND ${CMAKE_COMMAND} "-DBIN=${bin}" "-DARGS=replay;/nonexistent/run.csv" -DEXPECT_RC=2 "-DEXPECT_OUT=no such file" -P ${check})
  # A bus that does not open (exit 7): FirmwareBinary.ABusThatCannotBeOpenedExitsSevenAndCreatesNoLogDir.
  set_tests_properties(firmware_app_cli_help firmware_app_cli_dry_run firmware_app_cli_unknown_key firmware_app_cli_bad_transport
                       firmware_app_cli_one_sided_torque_range firmware_app_cli_oversized_torque_range
                       firmware_app_cli_no_config firmware_app_cli_replay_missing PROPERTIES LABELS firmware_app_cli)
endif()

# The binary's signal path, end to end against the support socketcand server.
if(TARGET firmware_app)
  add_executable(firmware_app_binary_tests binary_signal_test.cpp)
  target_link_libraries(firmware_app_binary_tests PRIVATE springbok::firmware_app springbok_socketcand_server GTest::gtest GTest::gtest_main)
  add_dependencies(firmware_app_binary_tests firmware_app)
  target_compile_definitions(firmware_app_binary_tests PRIVATE SPRINGBOK_CONFIG_DIR="${SPRINGBOK_CONFIG_DIR}"
                                                               FIRMWARE_APP_EXE="$<TARGET_FILE:firmware_app>")
  if(CMAKE_CROSSCOMPILING)
    list(LENGTH CMAKE_CROSSCOMPILING_EMULATOR emulator_words)
    if(emulator_words EQUAL 1)  # a launcher with its own flags (qemu -L DIR) is not passed
      target_compile_definitions(firmware_app_binary_tests PRIVATE FIRMWARE_APP_LAUNCHER="${CMAKE_CROSSCOMPILING_EMULATOR}")
    endif()
  endif()
  gtest_discover_tests(firmware_app_binary_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS firmware_app_cli TIMEOUT 120)
endif()
