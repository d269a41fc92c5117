# Command lines (qvsim_cli): the qvsim verbs' and the service binaries' flags, declared through
# cli_args.hpp's handles, parsed by CLI11 (libcli11-dev, header-only) in cli_args.cpp alone.
find_package(CLI11 2.1 CONFIG REQUIRED)
add_library(qvsim_cli cli_args.cpp)
target_include_directories(qvsim_cli PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(qvsim_cli PUBLIC qvsim_core PRIVATE CLI11::CLI11 qvsim_warnings)
