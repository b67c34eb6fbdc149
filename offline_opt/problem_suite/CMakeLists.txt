# springbok::problem_suite: the solver's test and benchmark problems (Hock-Schittkowski,
# double integrator, pendulum), for tests/ and bench/ only.
add_library(springbok_problem_suite src/hock_schittkowski.cpp src/ocp_problems.cpp)
add_library(springbok::problem_suite ALIAS springbok_problem_suite)
target_include_directories(springbok_problem_suite PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_problem_suite PUBLIC springbok::solver PRIVATE springbok::model)
