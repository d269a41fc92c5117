# Each library is one folder; folders appear as the project grows.
foreach(lib physics estimation core messages bus mcap process cli report experiments)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
