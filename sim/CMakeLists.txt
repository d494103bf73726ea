# The simulation core: one library per stage.
add_library(myxo_core INTERFACE)
target_include_directories(myxo_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
target_link_libraries(myxo_core INTERFACE Eigen3::Eigen)

add_subdirectory(scenario)
add_subdirectory(forces)
add_subdirectory(integrate)
add_subdirectory(init)
add_subdirectory(analysis)
add_subdirectory(io)
add_subdirectory(run)
add_subdirectory(pipeline)
