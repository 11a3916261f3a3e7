# Host tools: analysis commands and (later) the CAN tool.
find_package(CLI11 CONFIG REQUIRED)    # Debian libcli11-dev, header-only: CLI11::CLI11
find_package(tomlplusplus REQUIRED)    # Debian libtomlplusplus-dev: tomlplusplus::tomlplusplus (shared lib)
find_package(benchmark QUIET)          # Debian libbenchmark-dev, for the run-time benchmark only

add_subdirectory(passivity)
add_subdirectory(can)
