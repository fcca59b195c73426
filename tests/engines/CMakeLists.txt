# The engines through the protocol: the Box2D baseline's physics checks (box2d_baseline/)
# and the cross-check of both engines on the same scene. Physics checks, not "it ran".
add_executable(test_engines test_box2d.cpp test_box2d_plate.cpp test_cross_check.cpp)
target_link_libraries(test_engines PRIVATE hopper_study hopper_interop hopper_compare GTest::gtest_main)
target_include_directories(test_engines PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(test_engines PRIVATE HOPPER_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                HOPPER_BUILD_DIR="${CMAKE_BINARY_DIR}")
include(GoogleTest)
gtest_discover_tests(test_engines DISCOVERY_TIMEOUT 30 PROPERTIES LABELS box2d TIMEOUT 300
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
