# MCAP recording format (https://mcap.dev/spec): crash-safe writer, validating reader, recovery.
# Our own implementation (Debian 12 packages no C++ MCAP library); standard C++, POSIX, zlib (its
# CRC-32, crc32.hpp) and libzstd / liblz4 (chunk compression, chunk_compression.hpp) only, no
# DDS: the recorder service feeds it serialized samples.
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(QVSIM_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(QVSIM_LZ4 REQUIRED IMPORTED_TARGET liblz4)
file(GLOB QVSIM_MCAP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_mcap ${QVSIM_MCAP_SOURCES})
target_include_directories(qvsim_mcap PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(qvsim_mcap PRIVATE ZLIB::ZLIB PkgConfig::QVSIM_ZSTD PkgConfig::QVSIM_LZ4 qvsim_warnings)
