cmake_minimum_required(VERSION 3.20)
project(tapsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(TAPSIM_BUILD_TESTS "Build the unit, integration and physics tests" ON)
option(TAPSIM_BUILD_BENCH "Build the benchmarks in bench/" OFF)
option(TAPSIM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TapsimHelpers)

find_package(absl CONFIG REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
# Debian's cpp-httplib is a compiled library: its pkg-config target carries
# the defines it was built with (TOOLCHAIN.md, pitfall 1).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The service: protobuf + gRPC (FindProtobuf module: Debian ships no config) and SQLite.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)

if(TAPSIM_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(TAPSIM_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
endif()

# The folders and the arrows between them (docs/architecture.md has the map;
# scripts/check-layering holds the code to it, from scripts/layering.rules):
#   util <- sim <- wire (with proto) <- report
#   wire <- server/store, server core <- server/grpc, server/http <- server/host
#   wire <- worker <- server/host (embedded workers)
#   wire, report <- client; the client's `tapsim run` alone links server/host.
# web/ (the dashboard's embedded files) is linked by server/host only.
# CMake dependencies are PRIVATE unless a public header needs them, so a
# target never inherits a dependency it did not ask for.
add_subdirectory(util)
add_subdirectory(sim)
add_subdirectory(proto)
add_subdirectory(wire)
add_subdirectory(report)
add_subdirectory(web)
add_subdirectory(worker)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(autoscale)
add_subdirectory(examples)
if(TAPSIM_BUILD_TESTS)
  add_subdirectory(tests)
  # `cmake --build B --target unit_tests`: only the unit-test binaries (the
  # sanitizer tree of .ci/run builds just these).
  get_property(tapsim_unit_tests GLOBAL PROPERTY TAPSIM_UNIT_TESTS)
  add_custom_target(unit_tests DEPENDS ${tapsim_unit_tests})
endif()
if(TAPSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# `cmake --install B [--prefix P]`: the four binaries in P/bin, the systemd
# units (ExecStart naming P/bin, written at install time so --prefix counts)
# in P/${TAPSIM_SYSTEMD_UNIT_DIR}, their example environment files and the
# Slurm job script in P/share/tapsim/.
include(GNUInstallDirs)
set(TAPSIM_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING
  "where `cmake --install` puts the systemd units, relative to the prefix")
install(TARGETS tapsim tapsim-server tapsim-worker tapsim-autoscale
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(unit tapsim-server tapsim-worker)
  install(CODE "
    set(TAPSIM_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
    configure_file(\"${PROJECT_SOURCE_DIR}/deploy/systemd/${unit}.service.in\"
      \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${TAPSIM_SYSTEMD_UNIT_DIR}/${unit}.service\" @ONLY)
    message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${TAPSIM_SYSTEMD_UNIT_DIR}/${unit}.service\")")
endforeach()
install(FILES deploy/systemd/server.env.example deploy/systemd/worker.env.example
  DESTINATION ${CMAKE_INSTALL_DATADIR}/tapsim/systemd)
install(PROGRAMS deploy/slurm/tapsim-worker.sbatch DESTINATION ${CMAKE_INSTALL_DATADIR}/tapsim/slurm)
install(FILES deploy/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
