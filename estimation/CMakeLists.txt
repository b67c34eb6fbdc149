# springbok::estimation: the run-time estimators (contact, base state, apex, energy
# meter) on model/. No allocation after construction, no clock, no I/O (docs/executive.md).
add_library(springbok_estimation src/momentum_observer.cpp src/base_estimator.cpp src/contact_detector.cpp)
add_library(springbok::estimation ALIAS springbok_estimation)
target_include_directories(springbok_estimation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(springbok_estimation PUBLIC springbok::model)
