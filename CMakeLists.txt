# rockex: GP + UKF rock capture with an excavator bucket, as DDS services.
cmake_minimum_required(VERSION 3.22)
project(rockex VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ROCKEX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROCKEX_WERROR "Treat warnings in rockex code as errors" ON)
# deploy/setup.sh builds on the machine that runs the code, so the GP's dense
# linear algebra may use every vector unit the CPU has (AVX2/FMA doubles the
# flops of SSE2). Turn off for a binary that must run on other CPUs (images).
option(ROCKEX_NATIVE "Use the build machine's AVX2/FMA when it has them" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

if(ROCKEX_NATIVE AND EXISTS /proc/cpuinfo)
  # AVX2 + FMA (x86-64-v3) when this CPU has them; not AVX-512, which buys
  # little here and trips GCC 12's -Wmaybe-uninitialized inside Eigen.
  file(READ /proc/cpuinfo _cpuinfo)
  if(_cpuinfo MATCHES " avx2" AND _cpuinfo MATCHES " fma")
    add_compile_options(-march=x86-64-v3)
    message(STATUS "rockex: building for x86-64-v3 (AVX2, FMA)")
  endif()
endif()

if(ROCKEX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(CycloneDDS REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(Protobuf REQUIRED)
find_package(spdlog REQUIRED)
find_package(box2d REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)

include(cmake/rockex.cmake)
enable_testing()

add_subdirectory(idl)

# Packages are discovered, so a new package is one folder with its own
# CMakeLists.txt and no edit here. ROCKEX_PACKAGES restricts the build to some
# of them (e.g. "common/util;common/dds;tests/integration/dds") while others
# are half-written.
set(ROCKEX_PACKAGES "" CACHE STRING "Only these package folders; empty: all")
foreach(area common services tests/unit tests/integration tests/system tests/bench)
  file(GLOB _pkgs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${area}/*)
  list(SORT _pkgs)
  foreach(_pkg ${_pkgs})
    file(RELATIVE_PATH _rel ${CMAKE_SOURCE_DIR} ${_pkg})
    if(ROCKEX_PACKAGES AND NOT _rel IN_LIST ROCKEX_PACKAGES)
      continue()
    endif()
    # The CLI links whatever libraries exist: it comes after every service.
    if(_rel STREQUAL "services/cli")
      continue()
    endif()
    if(IS_DIRECTORY ${_pkg} AND EXISTS ${_pkg}/CMakeLists.txt)
      add_subdirectory(${_pkg})
    endif()
  endforeach()
  if(area STREQUAL "services" AND EXISTS ${CMAKE_SOURCE_DIR}/services/cli/CMakeLists.txt
     AND (NOT ROCKEX_PACKAGES OR "services/cli" IN_LIST ROCKEX_PACKAGES))
    add_subdirectory(services/cli)
  endif()
endforeach()
