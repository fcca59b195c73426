# The Box2D baseline's tests (box2d_baseline/): physics checks, not "it ran".
add_executable(test_box2d test_box2d.cpp)
target_link_libraries(test_box2d PRIVATE hopper_box2d GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_box2d DISCOVERY_TIMEOUT 30 PROPERTIES LABELS box2d TIMEOUT 120)
