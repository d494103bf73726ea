# Analysis of frames (thesis 2.2, 2.3, 3.2, 4.2): alignment, orientation autocorrelation, speed,
# clusters, cluster tracking and stability, rotating aggregates, two-cell collision measures. Pure functions of
# frames, no file I/O (the whole-trajectory tool is tools/analyze_trajectory.cpp). See
# docs/ANALYSIS.md.
add_library(myxo_analysis STATIC
  alignment.cpp
  autocorrelation.cpp
  speed.cpp
  clusters.cpp
  rotation.cpp
  tracking.cpp
  collision.cpp)
target_include_directories(myxo_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_analysis PUBLIC myxo_core)
