# End-to-end tests: the real firmware_app binary against leg_sim serve over socketcand
# on the loopback interface. Test names carry "e2e" (ctest -R e2e); they run one at a
# time (each runs a few jumps of the firmware against the simulator).
if(TARGET leg_sim AND TARGET firmware_app)
  add_executable(firmware_e2e_tests firmware_e2e_test.cpp)
  target_link_libraries(firmware_e2e_tests PRIVATE springbok::firmware_app nlohmann_json::nlohmann_json GTest::gtest
                                                   GTest::gtest_main)
  add_dependencies(firmware_e2e_tests leg_sim firmware_app)
  target_compile_definitions(firmware_e2e_tests PRIVATE SPRINGBOK_CONFIG_DIR="${SPRINGBOK_CONFIG_DIR}"
                                                        LEG_SIM_EXE="$<TARGET_FILE:leg_sim>"
                                                        FIRMWARE_APP_EXE="$<TARGET_FILE:firmware_app>")
  gtest_discover_tests(firmware_e2e_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS e2e TIMEOUT 400 RUN_SERIAL TRUE)
endif()
