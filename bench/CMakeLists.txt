# Benchmarks (issue 4): Google Benchmark kernels and whole-run timings on a dense pile.
# Built only when Google Benchmark is found (the top CMakeLists checks); see bench/README.md.
add_library(hopper_bench_common STATIC dense_pile.cpp lammps_input.cpp)
target_link_libraries(hopper_bench_common PUBLIC hopper_study hopper_interop)

# Kernels: pair-force pass, neighbour-list build, full step, measurements.
add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE hopper_bench_common hopper_run benchmark::benchmark)
target_compile_definitions(bench_kernels PRIVATE HOPPER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Whole run: dense pile, outlet open, N steps, JSON timing (bench/whole_run.sh, lammps_compare.sh).
add_executable(hopper_bench_run dense_start.cpp)
target_link_libraries(hopper_bench_run PRIVATE hopper_bench_common CLI11::CLI11)
