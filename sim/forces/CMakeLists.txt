# Force laws (one file each), the right-hand side and the broad phase.
add_library(myxo_forces STATIC
  linear_spring.cpp angular_spring.cpp engine.cpp drag.cpp contacts.cpp bending_limiter.cpp
  neighbour_grid.cpp model.cpp calibration.cpp energy.cpp)
target_include_directories(myxo_forces PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_forces PUBLIC myxo_core OpenMP::OpenMP_CXX)
