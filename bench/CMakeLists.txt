# Benchmarks: not part of `all`; build with `cmake --build build --target bench`, run by hand.
# They print medians and ratios; timing never decides a test.
add_custom_target(bench)

add_executable(bench_sim EXCLUDE_FROM_ALL bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE myxo_init myxo_run)
add_dependencies(bench bench_sim)

# Renderer benchmark (see docs/RENDER.md).
add_executable(bench_render EXCLUDE_FROM_ALL bench_render.cpp)
target_link_libraries(bench_render PRIVATE myxo_render)
add_dependencies(bench bench_render)

# Work-precision comparison of the integrators (see docs/NUMERICS.md).
add_executable(bench_integrators EXCLUDE_FROM_ALL bench_integrators.cpp)
target_link_libraries(bench_integrators PRIVATE myxo_init myxo_run)
add_dependencies(bench bench_integrators)

# Cost of the optional-term machinery: the Model with contacts, reversals and restriction off
# against a hand-written right-hand side of springs + engine + drag.
add_executable(bench_terms EXCLUDE_FROM_ALL bench_terms.cpp)
target_link_libraries(bench_terms PRIVATE myxo_init myxo_run)
add_dependencies(bench bench_terms)

# One right-hand-side evaluation at Chapter 2 density: ns per particle, threads, a stretched
# spring (issue 12; see docs/NUMERICS.md "Kernel cost").
add_executable(bench_kernel EXCLUDE_FROM_ALL bench_kernel.cpp)
target_link_libraries(bench_kernel PRIVATE myxo_init myxo_run)
add_dependencies(bench bench_kernel)
