# Force laws (one file each in laws/, registered in laws.def), the body axes and the drag, the
# right-hand side (Model) and the broad phase.
file(GLOB law_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/laws/*.cpp)
add_library(myxo_forces STATIC ${law_sources} laws.cpp
  body_axes.cpp anisotropic_drag.cpp cell_stiffness.cpp neighbour_grid.cpp neighbour_list.cpp model.cpp calibration.cpp biofilm.cpp)
target_include_directories(myxo_forces PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_forces PUBLIC myxo_core OpenMP::OpenMP_CXX)
