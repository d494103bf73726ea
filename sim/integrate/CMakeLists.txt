# Integrators behind one interface (integrator.hpp): dopri5 (explicit), rosenbrock (stiff).
add_library(myxo_integrate STATIC dopri5.cpp rosenbrock.cpp block_lu.cpp factory.cpp step_controller.cpp)
target_include_directories(myxo_integrate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_integrate PUBLIC myxo_core OpenMP::OpenMP_CXX)
