# libFuzzer targets (docs/FORMAT.md "Reader limits" and docs/MODEL.md D50): the scenario reader,
# the CSV cell reader and the trajectory reader. Built only with -DMYXO_FUZZ=ON and clang++:
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
#         -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMYXO_FUZZ=ON
#   cmake --build build-fuzz --target fuzz_scenario fuzz_csv fuzz_trajectory fuzz_trajectory_raw
#   build-fuzz/fuzz/fuzz_csv -runs=1000000 fuzz/corpus/csv
# The libraries the targets link (and only those) get coverage instrumentation and ASan/UBSan;
# HDF5, toml++ and the C++ runtime are not instrumented (Debian's builds).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "MYXO_FUZZ needs clang++ (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
set(myxo_fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined
    -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignore.txt)  # Eigen (see the file)
foreach(lib myxo_scenario myxo_forces myxo_io)
  target_compile_options(${lib} PRIVATE ${myxo_fuzz_flags})
endforeach()

add_library(myxo_fuzz_h5 STATIC trajectory_builder.cpp)
target_link_libraries(myxo_fuzz_h5 PUBLIC myxo_io)
target_compile_options(myxo_fuzz_h5 PRIVATE ${myxo_fuzz_flags})

foreach(t scenario csv trajectory trajectory_raw)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
target_link_libraries(fuzz_scenario PRIVATE myxo_scenario)
target_link_libraries(fuzz_csv PRIVATE myxo_io)
target_link_libraries(fuzz_trajectory PRIVATE myxo_fuzz_h5)
target_link_libraries(fuzz_trajectory_raw PRIVATE myxo_io)
