add_library(myxo_io INTERFACE)
target_include_directories(myxo_io INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_io INTERFACE myxo_core)
