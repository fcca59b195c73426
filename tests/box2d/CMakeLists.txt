# The Box2D baseline's tests (box2d_baseline/): physics checks, not "it ran".
add_executable(test_box2d test_box2d.cpp test_cross_check.cpp)
target_link_libraries(test_box2d PRIVATE hopper_run GTest::gtest_main)
target_include_directories(test_box2d PRIVATE ${CMAKE_SOURCE_DIR})
include(GoogleTest)
gtest_discover_tests(test_box2d DISCOVERY_TIMEOUT 30 PROPERTIES LABELS box2d TIMEOUT 300
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
