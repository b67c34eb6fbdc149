# springbok::solver: the in-house nonlinear-programming solver (general NLPs with a
# sparse LDL' backend, optimal-control problems with a stage-wise Riccati backend). It
# knows no leg; offline_opt's problems are its users.
file(GLOB SPRINGBOK_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(springbok_solver ${SPRINGBOK_SOLVER_SOURCES})
add_library(springbok::solver ALIAS springbok_solver)
target_include_directories(springbok_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_solver PUBLIC Eigen3::Eigen)
