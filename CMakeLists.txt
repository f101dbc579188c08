cmake_minimum_required(VERSION 3.16)
project(splinecast VERSION 0.1.0 LANGUAGES C)

# Layers depend only downward: core (libc, libm, pthreads) <- image (OpenEXR,
# libpng, each optional) <- cli.  Tests and examples sit beside them.
option(SPLINECAST_WITH_OPENEXR "Write OpenEXR images (OpenEXRCore)" ON)
option(SPLINECAST_WITH_PNG "Write PNG previews (libpng)" ON)
option(SPLINECAST_NATIVE "Tune the core for this machine (-march=native)" ON)
option(SPLINECAST_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(BUILD_TESTING "Build the tests" ON)
option(SPLINECAST_INSTALL "Install rules (off when embedded, e.g. by the Python binding)" ON)
option(SPLINECAST_CLI "Build the splinecast command" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)

if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -pedantic)
  if(SPLINECAST_NATIVE)
    add_compile_options(-march=native)
  endif()
  if(SPLINECAST_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
  endif()
endif()
# POSIX interfaces (pthreads, mkstemp, fsync) under -std=c99.
add_compile_definitions(_POSIX_C_SOURCE=200809L)

find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(image)
if(SPLINECAST_CLI)
  add_subdirectory(cli)
endif()

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
