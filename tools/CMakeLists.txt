if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/qvsim/CMakeLists.txt)
  add_subdirectory(qvsim)
endif()
