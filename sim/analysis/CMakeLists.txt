# Analysis of frames (thesis 2.2, 2.3, 3.2, 4.2): alignment, orientation autocorrelation, speed,
# clusters, cluster tracking and stability, two-cell collision measures. See docs/ANALYSIS.md.
add_library(myxo_analysis STATIC
  alignment.cpp
  autocorrelation.cpp
  speed.cpp
  clusters.cpp
  tracking.cpp
  collision.cpp
  analyze_trajectory.cpp)
target_include_directories(myxo_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_analysis PUBLIC myxo_core)
# analyze_trajectory.cpp reads H5MD files and writes JSON.
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(myxo_analysis PRIVATE myxo_io nlohmann_json::nlohmann_json)
