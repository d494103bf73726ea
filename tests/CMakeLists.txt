# Every tests/test_<area>*.cpp is its own doctest executable and its own CTest test.
# test_render* link only the renderer; the others link the whole core.
find_package(doctest REQUIRED)
add_library(myxo_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(myxo_doctest_main PUBLIC doctest::doctest)

add_library(myxo_test_all INTERFACE)
target_link_libraries(myxo_test_all INTERFACE
  myxo_core myxo_scenario myxo_forces myxo_integrate myxo_init myxo_analysis myxo_io myxo_run
  myxo_pipeline myxo_tools)

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS test_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE myxo_doctest_main doctest::doctest)
  if(name MATCHES "^test_render")
    target_link_libraries(${name} PRIVATE myxo_render opencv_imgcodecs opencv_videoio)  # to read back
  else()
    target_link_libraries(${name} PRIVATE myxo_test_all)
  endif()
  target_compile_definitions(${name} PRIVATE
    MYXO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MYXO_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# The myxo command line: exit codes and one-line errors for bad scenarios, and the
# subcommands producing their outputs.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:myxo>
  ${CMAKE_CURRENT_BINARY_DIR}/cli_scratch)
set_tests_properties(cli PROPERTIES ENVIRONMENT "MYXO_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios")

# A trajectory written by `myxo run` opens in MDAnalysis's H5MD reader (atoms, frames, positions,
# box, times). Needs a python3 that imports MDAnalysis and h5py (Debian python3-mdanalysis,
# python3-h5py): /usr/bin/python3 first, since a python3 earlier on PATH (pyenv, venv) does not
# see Debian's packages.
find_program(MYXO_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MYXO_PYTHON3 NAMES python3)
add_test(NAME mdanalysis COMMAND ${MYXO_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/mdanalysis_test.py
  $<TARGET_FILE:myxo> ${CMAKE_CURRENT_BINARY_DIR}/mdanalysis_scratch)
set_tests_properties(mdanalysis PROPERTIES ENVIRONMENT "MYXO_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios")

# Full disk, failed writes and signals through the myxo executable (issue 15); the full-disk
# checks mount small tmpfs file systems when run as root (CI), and are skipped otherwise.
add_test(NAME reliability COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability_test.sh $<TARGET_FILE:myxo>
  ${CMAKE_CURRENT_BINARY_DIR}/reliability_scratch ${MYXO_PYTHON3})
set_tests_properties(reliability PROPERTIES ENVIRONMENT "MYXO_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios" TIMEOUT 300)

# `myxo produce` of two short movies, `myxo gallery`, and the page opened in headless Chromium
# (Debian's chromium): every <video> loads its metadata (duration > 0), every image loads, no
# sideways scrolling at phone width, a non-blank screenshot; a broken copy must be reported.
# Without chromium it fails, unless MYXO_SKIP_BROWSER=1 (then skipped, code 77). docs/GALLERY.md.
add_test(NAME gallery COMMAND ${MYXO_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/gallery_test.py
  $<TARGET_FILE:myxo> ${CMAKE_CURRENT_BINARY_DIR}/gallery_scratch)
set_tests_properties(gallery PROPERTIES ENVIRONMENT "MYXO_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios"
  SKIP_RETURN_CODE 77 TIMEOUT 600)

# A real single-node Slurm (munged, slurmctld, slurmd started and stopped by the test, as root):
# a 6-run sweep through `myxo sweep --slurm --submit` and `--collect` gives the local runner's
# table and bit-identical trajectories (issue 17). Skipped (77) without slurm-wlm and munge or
# without root, unless CI=true (then it fails).
add_test(NAME slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:myxo>
  ${CMAKE_CURRENT_BINARY_DIR}/slurm_scratch ${MYXO_PYTHON3})
set_tests_properties(slurm PROPERTIES ENVIRONMENT "MYXO_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios"
  SKIP_RETURN_CODE 77 TIMEOUT 400)  # above the script's own waits (<= 180 s + the local runs), so its EXIT trap stops the daemons
