# Applications on top of the simulation core: whole-trajectory analysis (`myxo analyze`),
# parameter sweeps (`myxo sweep`), work-precision of the integrators (`myxo precision`).
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
add_library(myxo_tools STATIC
  output.cpp
  analyze_trajectory.cpp
  sweep_spec.cpp
  sweep.cpp
  sweep_table.cpp
  sweep_slurm.cpp
  sweep_collect.cpp
  sweep_names.cpp
  sweep_flailing.cpp
  precision.cpp
  precision_io.cpp
  precision_plot.cpp
  produce.cpp
  produce_run.cpp
  produce_table.cpp
  produce_slurm.cpp
  gallery.cpp
  gallery_html.cpp)
target_include_directories(myxo_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myxo_tools PUBLIC myxo_pipeline myxo_analysis myxo_run myxo_scenario
  PRIVATE myxo_io nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
