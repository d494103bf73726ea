add_library(myxo_forces INTERFACE)
target_include_directories(myxo_forces INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_forces INTERFACE myxo_core)
