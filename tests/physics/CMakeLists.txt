# Independent references for the physics tests (analytic solutions, a tight reference integrator,
# finite differences): test-only code, never used by the library itself.
file(GLOB support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(qvsim_physics_test_support STATIC ${support_sources})
target_include_directories(qvsim_physics_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(qvsim_physics_test_support PUBLIC qvsim_physics PRIVATE qvsim_warnings)

qvsim_add_tests(LIBS qvsim_physics qvsim_physics_test_support)
