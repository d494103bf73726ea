# Off-screen renderer: knows frames, not forces. Placeholder until implemented.
add_library(myxo_render INTERFACE)
target_include_directories(myxo_render INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_render INTERFACE myxo_core)
