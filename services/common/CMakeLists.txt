# What the service binaries share (service_main.hpp: command line, logger, signals, JSON summary;
# events, SHA-256 (libcrypto's), the scenario's wheels as the physics model takes them).
find_package(spdlog REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
file(GLOB service_common_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_service_common ${service_common_sources})
target_include_directories(qvsim_service_common PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(qvsim_service_common PUBLIC qvsim_bus qvsim_core qvsim_cli spdlog::spdlog PRIVATE OpenSSL::Crypto
                      qvsim_warnings)
