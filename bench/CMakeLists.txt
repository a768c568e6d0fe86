find_package(benchmark REQUIRED)
# One benchmark program per source folder; see bench/README.md for figures.
