# Cross-architecture checks of the deterministic run-time code (docs/deploy.md). In the
# arm64 tree (cross-compiled; ctest runs it under qemu, CMAKE_CROSSCOMPILING_EMULATOR)
# each check runs the same program from the amd64 firmware-only tree
# (SPRINGBOK_NATIVE_BUILD_DIR; `make test-arm64` builds it) and compares outputs bytes.
set(SPRINGBOK_NATIVE_BUILD_DIR "" CACHE PATH "amd64 firmware-only build tree the arm64 results are compared with")

add_executable(runtime_bits runtime_bits.cpp)
target_link_libraries(runtime_bits PRIVATE springbok::model springbok::trajectories)

if(CMAKE_CROSSCOMPILING AND SPRINGBOK_NATIVE_BUILD_DIR)
  # The run-time physics, state by state.
  add_test(NAME deploy_runtime_bits_arm64_vs_amd64
           COMMAND ${CMAKE_COMMAND} -DNATIVE=${SPRINGBOK_NATIVE_BUILD_DIR}/tests/deploy/runtime_bits
                   -DCROSS=$<TARGET_FILE:runtime_bits> "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                   -DARGS=${SPRINGBOK_CONFIG_DIR}/awesome_leg.yaml -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/runtime_bits_outputs
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/same_output.cmake)
  set_tests_properties(deploy_runtime_bits_arm64_vs_amd64 PROPERTIES LABELS deploy)
endif()
