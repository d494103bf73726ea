# The run driver: model + integrator + events.
add_library(myxo_run STATIC simulation.cpp reversals.cpp power_balance.cpp)
target_include_directories(myxo_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_run PUBLIC myxo_core myxo_forces myxo_integrate OpenMP::OpenMP_CXX)
