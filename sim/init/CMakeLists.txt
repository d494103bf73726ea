add_library(myxo_init INTERFACE)
target_include_directories(myxo_init INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_init INTERFACE myxo_core)
