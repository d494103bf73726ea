# Benchmarks: built on demand (not part of `all`), run by hand. See bench/README.md.
