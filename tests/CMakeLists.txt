include(GoogleTest)
foreach(kind unit analytic regression alloc)
  file(GLOB SRC CONFIGURE_DEPENDS ${kind}/*.cpp)
  if(SRC)
    add_executable(test_${kind} ${SRC})
    target_link_libraries(test_${kind} PRIVATE hopper_run GTest::gtest_main)
    target_compile_definitions(test_${kind} PRIVATE HOPPER_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                   HOPPER_BUILD_DIR="${CMAKE_BINARY_DIR}")
    # Passive OpenMP waits: ctest runs tests side by side, and spinning threads would starve each other.
    gtest_discover_tests(test_${kind} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/engines/CMakeLists.txt)
  add_subdirectory(engines)
endif()
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:hopper>)
add_test(NAME movie COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot/test_movie.sh $<TARGET_FILE:hopper>)
