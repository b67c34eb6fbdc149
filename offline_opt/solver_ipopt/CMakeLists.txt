# springbok::solver_ipopt: the solver's Nlp solved by Ipopt (MUMPS), the reference that
# tests and benchmarks compare with and a user's --solver ipopt.
add_library(springbok_solver_ipopt src/ipopt_adapter.cpp)
add_library(springbok::solver_ipopt ALIAS springbok_solver_ipopt)
target_include_directories(springbok_solver_ipopt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_solver_ipopt PUBLIC springbok::solver PRIVATE Ipopt::Ipopt)
