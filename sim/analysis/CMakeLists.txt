# Analysis of frames: alignment, speed (more in the analysis issue).
add_library(myxo_analysis STATIC alignment.cpp)
target_include_directories(myxo_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_analysis PUBLIC myxo_core)
