cmake_minimum_required(VERSION 3.25)
project(springbok VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(SPRINGBOK_FIRMWARE_ONLY "Build only what the leg computer needs (no optimiser, simulator, MuJoCo, Ipopt)" OFF)
option(SPRINGBOK_BUILD_TESTS "Build the test suite" ON)
option(SPRINGBOK_BUILD_BENCH "Build the benchmarks" ON)
# Folders to leave out of this build tree (e.g. -DSPRINGBOK_EXCLUDE=sim while another
# folder is mid-change); their tests and benchmarks go with them.
set(SPRINGBOK_EXCLUDE "" CACHE STRING "Semicolon-separated folders to leave out")

add_compile_options(-Wall -Wextra -Wpedantic)
# Bit-identical results on amd64 and arm64 (a log recorded on one replays exactly on the
# other, docs/deploy.md): for C++, GCC contracts a*b+c into one fused multiply-add,
# rounded once, wherever the target has FMA (-ffp-contract=fast is its default even
# under -std=c++20). aarch64 always has FMA, the x86-64 baseline has none, so the same
# source would round differently on the two. Off for every target: the run-time
# libraries and every program or test that compiles their header templates (model/).
# It changes no amd64 code (no FMA to contract into) and costs arm64 nothing measurable.
add_compile_options(-ffp-contract=off)
# Eigen's NEON code fuses explicitly (pmadd is vfmaq_f64 when __ARM_FEATURE_FMA is
# defined), which -ffp-contract cannot reach: the stance dynamics and impact maps then
# differ from amd64 in the last bits (tests/deploy finds it). Without the macro Eigen
# multiplies and adds separately, in the same order as SSE2 does on amd64.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  add_compile_options(-U__ARM_FEATURE_FMA)
endif()

# Dependencies, all Debian packages (scripts/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(NOT SPRINGBOK_FIRMWARE_ONLY)
  find_package(SUNDIALS 6 REQUIRED)
  find_package(mujoco REQUIRED)
  find_package(Ipopt REQUIRED)
endif()

# Python with matplotlib for plots: Debian's interpreter first (python3-matplotlib
# installs there), whatever python3 is on PATH otherwise.
find_program(SPRINGBOK_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SPRINGBOK_PYTHON)
  find_program(SPRINGBOK_PYTHON NAMES python3 REQUIRED)
endif()
set(SPRINGBOK_SCRIPTS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
set(SPRINGBOK_CONFIG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/config)

# One library per folder; folders are listed in dependency order (see ARCHITECTURE).
set(SPRINGBOK_RUNTIME_FOLDERS model trajectories estimation fsm firmware_app)
set(SPRINGBOK_DESIGN_FOLDERS offline_opt sim)
foreach(folder IN LISTS SPRINGBOK_RUNTIME_FOLDERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt AND NOT folder IN_LIST SPRINGBOK_EXCLUDE)
    add_subdirectory(${folder})
  endif()
  if(folder STREQUAL "model")
    add_subdirectory(cli)
  endif()
  if(folder STREQUAL "model" AND NOT SPRINGBOK_FIRMWARE_ONLY)
    foreach(design IN LISTS SPRINGBOK_DESIGN_FOLDERS)
      if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${design}/CMakeLists.txt AND NOT design IN_LIST SPRINGBOK_EXCLUDE)
        add_subdirectory(${design})
      endif()
    endforeach()
  endif()
endforeach()

if(SPRINGBOK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
# The leg computer's Debian package (make package / package-arm64): packaging/.
if(SPRINGBOK_FIRMWARE_ONLY)
  add_subdirectory(packaging)
endif()
if(SPRINGBOK_BUILD_BENCH AND NOT SPRINGBOK_FIRMWARE_ONLY)
  find_package(benchmark REQUIRED)
  if(NOT TARGET springbok_test_support)
    add_subdirectory(tests/support)
  endif()
  add_subdirectory(bench)
endif()
