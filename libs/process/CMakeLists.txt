# Child processes (qvsim_process): start a program, stream its output line by line with a prefix,
# signal it, wait with a bound. POSIX only: no DDS, no services.
find_package(Threads REQUIRED)
file(GLOB process_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_process ${process_sources})
target_include_directories(qvsim_process PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(qvsim_process PUBLIC Threads::Threads PRIVATE qvsim_warnings)
