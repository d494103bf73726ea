# Benchmarks: not part of `all`; build with `cmake --build build --target bench`, run by hand.
add_custom_target(bench)
add_executable(bench_sim EXCLUDE_FROM_ALL bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE myxo_init myxo_run)
add_dependencies(bench bench_sim)
add_executable(bench_integrators EXCLUDE_FROM_ALL bench_integrators.cpp)
target_link_libraries(bench_integrators PRIVATE myxo_init myxo_run)
add_dependencies(bench bench_integrators)
