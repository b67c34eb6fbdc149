add_library(springbok_model
  src/strict_yaml.cpp
  src/leg_config.cpp
  src/leg_model.cpp
  src/battery.cpp
  src/impact.cpp
  src/derivatives.cpp
  src/leg_terms.cpp
  src/leg_terms_generated.cpp
  src/fast_derivatives.cpp)
add_library(springbok::model ALIAS springbok_model)
target_include_directories(springbok_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_model PUBLIC Eigen3::Eigen yaml-cpp)
