# MCAP recording format (https://mcap.dev/spec): crash-safe writer, validating reader, recovery.
# Our own implementation (Debian 12 packages no C++ MCAP library); standard C++, POSIX and zlib
# (its CRC-32, crc32.hpp) only, no DDS: the recorder service feeds it serialized samples.
find_package(ZLIB REQUIRED)
file(GLOB QVSIM_MCAP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_mcap ${QVSIM_MCAP_SOURCES})
target_include_directories(qvsim_mcap PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(qvsim_mcap PRIVATE ZLIB::ZLIB qvsim_warnings)
