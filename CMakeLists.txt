cmake_minimum_required(VERSION 3.18)
project(edmd VERSION 0.1.0 DESCRIPTION "Event-driven molecular dynamics of hard discs in 2D"
        LANGUAGES C)

# The version is written here only: the library reports it (edmd_version), pyedmd's
# __version__ repeats the library's, and pip reads it from this line (pyproject.toml's
# regex metadata provider).

option(EDMD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EDMD_NATIVE "Optimise for this machine's processor (-march=native)" OFF)
# Test builds only: edmd_run checks the grid, the queue and the schedule every few thousand
# events (libedmd/src/invariants.c); off, the event loop is compiled without the call.
option(EDMD_CHECK_INVARIANTS "Check the engine's invariants during runs (slow; for tests)" OFF)
if(DEFINED SKBUILD)
  set(_edmd_extras OFF)
else()
  set(_edmd_extras ${PROJECT_IS_TOP_LEVEL})
endif()
option(EDMD_BUILD_TESTS "Build the C tests" ${_edmd_extras})
option(EDMD_BUILD_BENCH "Build the benchmark" ${_edmd_extras})
option(EDMD_BUILD_EXAMPLES "Build the example programs" ${_edmd_extras})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(GSL REQUIRED)
# Random123 (header-only): the thermostat's counter-based generator, Philox4x32-10
find_path(EDMD_RANDOM123_INCLUDE_DIR Random123/philox.h)
if(NOT EDMD_RANDOM123_INCLUDE_DIR)
  message(FATAL_ERROR "Random123's headers (Random123/philox.h) not found: install them "
          "(Debian/Ubuntu: apt-get install librandom123-dev; or scripts/setup.sh), or point "
          "EDMD_RANDOM123_INCLUDE_DIR at the directory holding Random123/")
endif()

# Flags every target of this project gets (strict C99 warnings, sanitizers, native).
add_library(edmd_build_flags INTERFACE)
target_compile_options(edmd_build_flags INTERFACE
  $<$<C_COMPILER_ID:GNU,Clang,AppleClang>:-Wall -Wextra -pedantic>)
if(EDMD_SANITIZE)
  target_compile_options(edmd_build_flags INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(edmd_build_flags INTERFACE -fsanitize=address,undefined)
endif()
if(EDMD_NATIVE)
  target_compile_options(edmd_build_flags INTERFACE -march=native)
endif()
if(EDMD_CHECK_INVARIANTS)
  # (on the tests too, which expect the run's own checks only where they are compiled in)
  target_compile_definitions(edmd_build_flags INTERFACE EDMD_CHECK_INVARIANTS=1)
endif()

add_subdirectory(libedmd)

if(EDMD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/c)
endif()
if(EDMD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(EDMD_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
