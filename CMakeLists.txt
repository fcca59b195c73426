cmake_minimum_required(VERSION 3.25)
project(hopper VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
# No -ffast-math: results must be bit-identical for a scene, seed and thread count.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# No fused multiply-add either: GCC contracts a*b+c by default in C++ wherever the target
# has FMA (the AVX2 and AVX-512 pair kernels, a -march=native build), which would make a
# pair's force differ in the last bit between SIMD targets and CPUs. Off, every target
# computes the scalar reference's bits (ARCHITECTURE.md, "Determinism").
add_compile_options(-ffp-contract=off)
option(HOPPER_NATIVE "tune for this CPU (-march=native); off keeps binaries portable" OFF)
if(HOPPER_NATIVE)
  add_compile_options(-march=native)
endif()
option(HOPPER_SANITIZE "build with address and undefined-behaviour sanitizers" OFF)
if(HOPPER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets (tests/fuzz, scripts/fuzz.sh): every library is instrumented for
# coverage and built with ASan + UBSan, so a finding anywhere below a target stops it.
option(HOPPER_FUZZ "build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(HOPPER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HOPPER_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra)
# The project's code builds warning-free with Debian 12's GCC; scripts/build.sh (and so CI)
# turns warnings into errors so that it stays so. Dependencies are system packages (-isystem).
option(HOPPER_WERROR "treat warnings as errors" OFF)
if(HOPPER_WERROR)
  add_compile_options(-Werror)
endif()

find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# Boost.Math (header-only): the distribution functions of the statistics in measure/ and compare/.
find_package(Boost REQUIRED)
find_package(OpenMP REQUIRED)
find_package(GTest REQUIRED)
find_package(box2d REQUIRED)
# Google Highway (libhwy-dev): the SIMD pair kernel's portable vectors and runtime dispatch.
find_package(hwy REQUIRED)
find_package(benchmark QUIET)

# generated/version.hpp: the version and `git describe`, written now and refreshed at every build.
get_directory_property(HOPPER_OPTIONS COMPILE_OPTIONS)
string(TOUPPER "${CMAKE_BUILD_TYPE}" HOPPER_BT)
string(JOIN " " HOPPER_BUILD ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_SYSTEM_PROCESSOR}
       ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${HOPPER_BT}} ${HOPPER_OPTIONS})
set(HOPPER_VERSION_ARGS -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/version.hpp
    -DPROJECT_VERSION=${PROJECT_VERSION} "-DHOPPER_BUILD=${HOPPER_BUILD}" -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${HOPPER_VERSION_ARGS})
add_custom_target(hopper_version ALL
  COMMAND ${CMAKE_COMMAND} ${HOPPER_VERSION_ARGS}
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/version.hpp
  VERBATIM
  COMMENT "version.hpp from git describe")

# core/: what every engine and every measurement shares: the scene (reader, defaults
# table), the contact law and material, walls, recycling placement, the Simulator
# interface and the Snapshot.
file(GLOB CORE_SRC CONFIGURE_DEPENDS core/*.cpp)
add_library(hopper_core STATIC ${CORE_SRC})
target_include_directories(hopper_core PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(hopper_core PUBLIC fmt::fmt tomlplusplus::tomlplusplus Eigen3::Eigen)
add_dependencies(hopper_core hopper_version)

# engine/: the DEM engine: grain state, neighbour search, integrator, force passes.
file(GLOB ENGINE_SRC CONFIGURE_DEPENDS engine/*.cpp)
add_library(hopper_engine STATIC ${ENGINE_SRC})
target_link_libraries(hopper_engine PUBLIC hopper_core OpenMP::OpenMP_CXX PRIVATE hwy::hwy)

# io/: atomic files, hashes, snapshot writers, the typed results and their JSON.
file(GLOB IO_SRC CONFIGURE_DEPENDS io/*.cpp)
add_library(hopper_io STATIC ${IO_SRC})
target_link_libraries(hopper_io PUBLIC hopper_core nlohmann_json::nlohmann_json)

# measure/: the observers: measurements from snapshots, shared by both engines.
file(GLOB MEASURE_SRC CONFIGURE_DEPENDS measure/*.cpp)
add_library(hopper_measure STATIC ${MEASURE_SRC})
target_link_libraries(hopper_measure PUBLIC hopper_io Boost::boost)

# box2d_baseline/: the same scene as Box2D rigid bodies.
file(GLOB BOX2D_SRC CONFIGURE_DEPENDS box2d_baseline/*.cpp)
add_library(hopper_box2d STATIC ${BOX2D_SRC})
target_link_libraries(hopper_box2d PUBLIC hopper_core box2d::box2d)

# compare/: `hopper compare`: two results or sweeps read from their files, judged by
# tolerance sets. It needs the files' readers (io/) and the statistics (measure/stats: one
# rule each for standard errors, chi^2 and Poisson intervals), no engine and no run.
file(GLOB COMPARE_SRC CONFIGURE_DEPENDS compare/*.cpp)
add_library(hopper_compare STATIC ${COMPARE_SRC})
target_link_libraries(hopper_compare PUBLIC hopper_io hopper_measure Boost::boost)

# run/: one run above any engine: the run loop, phases, pour, piles and checkpoints,
# snapshot files, progress, derived quantities, the engine factory.
file(GLOB RUN_SRC CONFIGURE_DEPENDS run/*.cpp)
add_library(hopper_run STATIC ${RUN_SRC})
target_link_libraries(hopper_run PUBLIC hopper_measure hopper_engine hopper_box2d)

# study/: many runs: the sweep runner, sweep files, tables and fits, Slurm and GNU
# parallel output, the clogging study, the trade study and its clogging counterpart.
file(GLOB STUDY_SRC CONFIGURE_DEPENDS study/*.cpp)
add_library(hopper_study STATIC ${STUDY_SRC})
target_link_libraries(hopper_study PUBLIC hopper_run hopper_compare)  # compare/stats: Welch and KS of the clogging trade study

# interop/: another code (LAMMPS): the deck export, the dump reader, the replay of dumps.
file(GLOB INTEROP_SRC CONFIGURE_DEPENDS interop/*.cpp)
add_library(hopper_interop STATIC ${INTEROP_SRC})
target_link_libraries(hopper_interop PUBLIC hopper_run)

add_executable(hopper app/main.cpp app/cli_errors.cpp app/input_checks.cpp app/python_tool.cpp app/scene_args.cpp
  app/cmd_run.cpp app/cmd_study.cpp app/cmd_sweep.cpp app/cmd_lammps.cpp app/cmd_params.cpp app/cmd_tools.cpp)
target_link_libraries(hopper PRIVATE hopper_study hopper_interop hopper_compare CLI11::CLI11)

enable_testing()
add_subdirectory(tests)
if(HOPPER_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()

# Install: `cmake --install build --prefix P` puts the binary in P/bin and its data in
# P/share/hopper: python/hopperplot (the figures of `hopper plot`, `movie`, `compare
# --report`), tolerances/*.toml (`hopper compare`), scenes/*.toml. The binary finds them from
# its own location, BIN/../share/hopper (core/resources.cpp: keep these two folder names),
# so a prefix can be moved; HOPPER_DATA_DIR overrides; a build-tree hopper uses the source tree.
install(TARGETS hopper RUNTIME DESTINATION bin)
install(DIRECTORY scripts/hopperplot DESTINATION share/hopper/python
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY data/tolerances data/scenes DESTINATION share/hopper FILES_MATCHING PATTERN "*.toml")

# `cpack -G DEB` in the build folder: hopper_VERSION_amd64.deb installing under /usr. The
# depends are the Debian 12 packages of the libraries `ldd hopper` shows, and the Python
# the figures need (python3-matplotlib brings python3-pil); ffmpeg draws MP4 movies.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME hopper)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "DEM of bidisperse granular flow through a 2D hopper")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "hopper maintainers <maintainers@users.noreply.hopper.example>")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libc6 (>= 2.35), libstdc++6 (>= 12), libgcc-s1, libgomp1, libfmt9, libtomlplusplus3, libbox2d2, libhwy1, python3, python3-matplotlib, python3-numpy")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS ffmpeg)
include(CPack)
