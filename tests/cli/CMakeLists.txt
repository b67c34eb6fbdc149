# springbok::cli in process: the output/input path checks of cli::run and OutputFile.
springbok_add_gtest(cli_tests SOURCES cli_test.cpp LIBS springbok::cli)
