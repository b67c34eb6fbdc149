# Fuzz targets, one LLVMFuzzerTestOneInput each (docs/testing.md). In the default build
# each is linked with fuzz_replay_main.cpp and runs as a ctest test: the committed
# corpus, then a bounded number of seeded mutations (seconds). With
# SPRINGBOK_LIBFUZZER=ON (clang; `make fuzz`) they are libFuzzer binaries instead.
option(SPRINGBOK_LIBFUZZER "Link the fuzz targets with libFuzzer (clang) instead of the corpus replay driver" OFF)
if(SPRINGBOK_LIBFUZZER AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SPRINGBOK_LIBFUZZER needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()

set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
# name, libraries, executions in `make test`, extra corpus (the shipped configs for the loader)
function(springbok_add_fuzz name libs executions)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE ${libs})
  if(SPRINGBOK_LIBFUZZER)
    target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${name}_fuzz PRIVATE fuzz_replay_main.cpp)
    add_test(NAME fuzz_${name} COMMAND ${name}_fuzz ${executions} 22 ${corpus}/${name} ${ARGN})
    set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
endfunction()

springbok_add_fuzz(config "springbok::firmware_app;springbok::fsm;springbok::model" 1000 ${SPRINGBOK_CONFIG_DIR})
springbok_add_fuzz(mit_codec springbok::firmware_app 200000)
springbok_add_fuzz(socketcand_framer springbok::firmware_app 50000)
springbok_add_fuzz(candump springbok::firmware_app 50000)
springbok_add_fuzz(log_replay "springbok::firmware_app;springbok::fsm" 1000)
