cmake_minimum_required(VERSION 3.25)
project(sam VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(SAM_WITH_TORCH "Build the stages that need LibTorch (nn, nodes, edges, train, nav)" ON)
option(SAM_BUILD_TESTS "Build the tests" ON)
option(SAM_FUZZ "Build the libFuzzer targets in fuzz/ (clang, SAM_WITH_TORCH=OFF; eval/fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra)

# Sanitizers for every target, as -fsanitize= takes them: "address,undefined" or "thread"
# (CMakePresets.json: asan, tsan; README.md, "Sanitizers"). Undefined behaviour stops the program,
# so a test that hits it fails instead of printing a line and passing.
set(SAM_SANITIZE "" CACHE STRING "Sanitizers for every target (-fsanitize=...), e.g. address,undefined or thread; empty: none")
if(SAM_SANITIZE)
  add_compile_options(-fsanitize=${SAM_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${SAM_SANITIZE})
  if(SAM_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

# Where tests and benchmarks find data: never the working directory.
set(SAM_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
get_filename_component(SAM_SHARED_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared ABSOLUTE)
set(SAM_REFERENCE_DIR ${SAM_SHARED_DIR}/data/reference CACHE PATH "Reference maps (read-only, optional)")

find_package(Boost REQUIRED COMPONENTS graph)
find_package(nlohmann_json REQUIRED)
find_package(EXPAT REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
if(SAM_WITH_TORCH)
  # Here, not in a stage folder: imported targets are visible only below where they are found,
  # and the LibTorch stages, their tests and tools all need them.
  find_package(Torch REQUIRED)
endif()

if(SAM_FUZZ)
  include(fuzz/instrument.cmake)  # before lib/: the libraries the fuzz targets link are instrumented too
endif()

add_subdirectory(lib)
add_subdirectory(docs/man)  # man pages and the tools' --help examples (docs/man/CMakeLists.txt)
add_subdirectory(tools)
include(SamInstall)  # install rules, the CMake package, sam.pc, the Debian package (after lib/ and tools/)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/eval/CMakeLists.txt)
  add_subdirectory(eval)  # benchmarks, not run by the tests
endif()

if(SAM_FUZZ)
  add_subdirectory(fuzz)
endif()

if(SAM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
