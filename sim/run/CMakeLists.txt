add_library(myxo_run INTERFACE)
target_include_directories(myxo_run INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_run INTERFACE myxo_core)
