# Cross-architecture checks of the deterministic run-time code (docs/deploy.md). In the
# arm64 tree (cross-compiled; ctest runs it under qemu, CMAKE_CROSSCOMPILING_EMULATOR)
# each check runs the same program from the amd64 firmware-only tree
# (SPRINGBOK_NATIVE_BUILD_DIR; `make test-arm64` builds it) and compares outputs bytes.
set(SPRINGBOK_NATIVE_BUILD_DIR "" CACHE PATH "amd64 firmware-only build tree the arm64 results are compared with")
set(SPRINGBOK_AMD64_SIM_BUILD_DIR "" CACHE PATH "amd64 full build tree whose sim/leg_sim plays the leg for the run replayed on arm64")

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

# A run recorded on amd64 (the firmware-only tree's firmware_app, built from the same
# source as this tree, jumping leg_sim's simulated leg) replays on arm64: `firmware_app
# replay` re-runs the executive on the logged inputs and demands the logged outputs bit
# for bit; the amd64 build replays it too, and the two replays must print the same.
if(CMAKE_CROSSCOMPILING AND SPRINGBOK_NATIVE_BUILD_DIR AND SPRINGBOK_AMD64_SIM_BUILD_DIR AND TARGET firmware_app)
  set(run_dir ${CMAKE_CURRENT_BINARY_DIR}/amd64_run)
  add_test(NAME deploy_record_amd64_run
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/record_amd64_run.sh ${SPRINGBOK_AMD64_SIM_BUILD_DIR}/sim/leg_sim
                   ${SPRINGBOK_NATIVE_BUILD_DIR}/firmware_app/firmware_app ${SPRINGBOK_CONFIG_DIR} ${run_dir} 1)
  set_tests_properties(deploy_record_amd64_run PROPERTIES FIXTURES_SETUP amd64_run LABELS deploy RUN_SERIAL TRUE
                       TIMEOUT 300)
  add_test(NAME deploy_replay_arm64_of_amd64_run
           COMMAND ${CMAKE_COMMAND} -DNATIVE=${SPRINGBOK_NATIVE_BUILD_DIR}/firmware_app/firmware_app
                   -DCROSS=$<TARGET_FILE:firmware_app> "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                   "-DARGS=replay;${run_dir}/run.csv" -DOUT_DIR=${run_dir}/replays
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/same_output.cmake)
  set_tests_properties(deploy_replay_arm64_of_amd64_run PROPERTIES FIXTURES_REQUIRED amd64_run LABELS deploy)
endif()
