# libFuzzer targets (configure with -DHOPPER_FUZZ=ON and clang; run by scripts/fuzz.sh).
foreach(target fuzz_scene fuzz_state)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE hopper_study hopper_interop)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
