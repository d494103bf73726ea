# Initial configurations.
add_library(myxo_init STATIC init.cpp spiral.cpp dropped.cpp)
target_include_directories(myxo_init PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_init PUBLIC myxo_core myxo_forces)
