# Benchmarks: built on demand (not part of `all`), run by hand. See bench/README.md.

# Renderer benchmark (owned by the renderer; see docs/RENDER.md).
add_executable(bench_render EXCLUDE_FROM_ALL bench_render.cpp)
target_link_libraries(bench_render PRIVATE myxo_render)
