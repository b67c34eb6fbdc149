# springbok::cli: what every command-line tool shares (error reporting and exit
# codes, output files that never appear half-written, plotting through matplotlib).
add_library(springbok_cli src/cli.cpp)
add_library(springbok::cli ALIAS springbok_cli)
target_include_directories(springbok_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_cli PUBLIC springbok::model CLI11::CLI11)
target_compile_definitions(springbok_cli PRIVATE
  SPRINGBOK_PYTHON="${SPRINGBOK_PYTHON}" SPRINGBOK_SCRIPTS_DIR="${SPRINGBOK_SCRIPTS_DIR}")
