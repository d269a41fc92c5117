# Test samples for every topic (valid, compared field by field, and invalid with the reason), and
# a passive listener that decodes SPDP announcements off the loopback wire.
add_library(qvsim_bus_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/samples.cpp
                                          ${CMAKE_CURRENT_SOURCE_DIR}/support/spdp_listener.cpp)
target_include_directories(qvsim_bus_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qvsim_bus_test_support PUBLIC qvsim_bus GTest::gtest PRIVATE qvsim_warnings)

# Vendor libraries: the network-rule test loads the shipped vendor configuration files with both
# vendors' own parsers.
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
qvsim_add_tests(LIBS qvsim_bus qvsim_bus_test_support fastrtps CycloneDDS::ddsc)
target_compile_definitions(bus_qos_profile_test PRIVATE QVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(bus_network_rule_test PRIVATE QVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
