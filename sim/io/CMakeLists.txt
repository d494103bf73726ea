# Trajectory I/O: H5MD trajectory files (HDF5 C API) and CSV initial configurations.
# FindHDF5 probes the C wrapper compiler with a C try_compile, so C must be enabled.
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)

# src/hdf5.* wraps the HDF5 C API (private); src/h5md_* is myxo's H5MD layout on top of it.
add_library(myxo_io STATIC
  src/hdf5.cpp
  src/hdf5_inspect.cpp
  src/h5md_layout.cpp
  src/h5md_writer.cpp
  src/h5md_reader.cpp
  src/csv_cells.cpp)
target_include_directories(myxo_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# HDF5 is PUBLIC so that tests (and tools) can inspect or craft files with the C API.
if(TARGET HDF5::HDF5)
  target_link_libraries(myxo_io PUBLIC myxo_core HDF5::HDF5)
else()
  target_include_directories(myxo_io SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(myxo_io PUBLIC ${HDF5_DEFINITIONS})
  target_link_libraries(myxo_io PUBLIC myxo_core ${HDF5_C_LIBRARIES})
endif()
