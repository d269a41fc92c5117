qvsim_add_tests(LIBS ${service_test_libs})
