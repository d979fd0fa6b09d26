cmake_minimum_required(VERSION 3.18)
project(cmlarm VERSION 0.1.0 DESCRIPTION "Robot arm control via cognitive map learners" LANGUAGES CXX)

option(CMLARM_BUILD_TESTS "Build the C++ unit tests (GoogleTest) and register them with ctest" OFF)
option(CMLARM_BUILD_PYTHON "Build the pybind11 module cmlarm._core" OFF)
option(CMLARM_BUILD_EXAMPLES "Build the example controller and test it against the installed package" OFF)
option(CMLARM_WERROR "Treat compiler warnings as errors" OFF)
# The CMLs, codebooks and factorizers are templates on the scalar; Python uses them for complex64 only, so
# the Python module's build (pyproject.toml) turns this off and compiles about half as much.
option(CMLARM_COMPLEX128 "Instantiate the CMLs, codebooks and factorizers for complex128 as well as complex64" ON)
# -march=native lets Eigen use the machine's vector units (AVX2/AVX-512, FMA): 2-4x faster codebook
# products (benchmarks/bench_factorize.py). The flag is a PUBLIC requirement of cmlarm::cmlarm, so that
# every user of the headers agrees on Eigen's alignment. Turn it off for binaries that must run on
# other machines: pip install . -Ccmake.define.CMLARM_NATIVE=OFF
option(CMLARM_NATIVE "Compile for this machine's instruction set (-march=native)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Eigen 3.4: a system package (Debian's libeigen3-dev) is preferred; without one, the cmeel-eigen
# wheel (in pyproject's build-system.requires, or pip-installed for a plain CMake build) provides it
# under <prefix>/cmeel.prefix for some prefix of CMAKE_PREFIX_PATH.
include(cmake/FindEigenWithCmeel.cmake)

find_package(Threads REQUIRED)

# Warnings for every target of the project. GCC 12 reports a false -Wuse-after-free inside Eigen's
# aligned allocator (Eigen/src/Core/util/Memory.h), so that one check is off.
function(cmlarm_warnings target)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
    target_compile_options(${target} PRIVATE -Wno-use-after-free)
  endif()
  # With -march=native on AVX-512 machines GCC 12 reports false -W(maybe-)uninitialized inside its own
  # intrinsics header (avx512fintrin.h, reached through Eigen's packet math).
  if(CMLARM_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
  if(CMLARM_WERROR)
    target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Werror>)
  endif()
endfunction()

add_subdirectory(cpp)

if(CMLARM_BUILD_PYTHON)
  add_subdirectory(cpp/bindings)
endif()

if(CMLARM_BUILD_TESTS OR CMLARM_BUILD_EXAMPLES)
  enable_testing()
endif()
if(CMLARM_BUILD_TESTS)
  add_subdirectory(cpp/tests)
endif()
if(CMLARM_BUILD_EXAMPLES)
  add_subdirectory(cpp/examples)
endif()
