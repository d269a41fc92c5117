# Tests mirror services/: one folder per service and common/; the loops composed of several
# services (closed_loop, full_loop) stay here. Their shared helpers (a wheel plant, in-process
# bus fixtures) are one header library.
add_library(qvsim_services_test_support INTERFACE)
target_include_directories(qvsim_services_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

# Every service library that exists (the folders appear as the services are written).
set(service_test_libs qvsim_service_common qvsim_services_test_support)
foreach(service dynamics sensors estimator controller recorder)
  if(TARGET qvsim_${service}_service)
    list(APPEND service_test_libs qvsim_${service}_service)
  endif()
endforeach()
qvsim_add_tests(LIBS ${service_test_libs})
foreach(folder common controller dynamics estimator sensors recorder)
  add_subdirectory(${folder})
endforeach()

# Tests that load the shipped scenarios find them through this path.
foreach(name closed_loop_test full_loop_test)
  target_compile_definitions(services_${name} PRIVATE QVSIM_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
endforeach()
