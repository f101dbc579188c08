cmake_minimum_required(VERSION 3.16)
# One version source: the public header.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/core/splinecast.h SC_VERSION_LINES
  REGEX "^#define SC_VERSION_(MAJOR|MINOR|PATCH) +[0-9]+$")
foreach(part MAJOR MINOR PATCH)
  string(REGEX REPLACE ".*#define SC_VERSION_${part} +([0-9]+).*" "\\1" SC_V_${part} "${SC_VERSION_LINES}")
endforeach()
project(splinecast VERSION ${SC_V_MAJOR}.${SC_V_MINOR}.${SC_V_PATCH} LANGUAGES C)

# Layers depend only downward: core (libc, libm, pthreads) <- store <-
# session <- scene (cJSON, Embree optional); image (OpenEXR, libpng, each
# optional) on the core; lib/ makes libsplinecast of them; samples and cli
# above.  Tests and examples sit beside them.
option(SPLINECAST_WITH_OPENEXR "Write OpenEXR images (OpenEXRCore)" ON)
option(SPLINECAST_WITH_PNG "Write PNG previews (libpng)" ON)
option(SPLINECAST_WITH_EMBREE "Embree ray set-up for multi-patch scenes" ON)
option(SPLINECAST_SCENES "Scenes of several patches (cJSON scene files)" ON)
option(SPLINECAST_NATIVE "Tune everything for this machine (-march=native): the
  library then runs only on CPUs like it; off, the kernels are built for
  several instruction sets and chosen at run time" OFF)
option(SPLINECAST_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SPLINECAST_TSAN "Build with ThreadSanitizer (not with SPLINECAST_SANITIZE)" OFF)
option(BUILD_TESTING "Build the tests" ON)
option(SPLINECAST_INSTALL "Install rules (off when embedded, e.g. by the Python binding)" ON)
option(SPLINECAST_CLI "Build the splinecast command" ON)
option(SPLINECAST_FUZZ "Build the libFuzzer harnesses (clang; instruments everything)" OFF)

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
  # The colour kernel passes 8-lane vectors to always-inline helpers; GCC's
  # note that such an argument's ABI changed in GCC 4.6 concerns calls
  # across objects, which these never are.
  if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-psabi)
  endif()
  if(SPLINECAST_NATIVE)
    add_compile_options(-march=native)
  endif()
  if(SPLINECAST_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=undefined -g)
    add_link_options(-fsanitize=address,undefined)
  endif()
  if(SPLINECAST_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
  endif()
  if(SPLINECAST_TSAN)
    add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
    add_link_options(-fsanitize=thread)
  endif()
endif()
# POSIX interfaces (pthreads, mkstemp, fsync) under -std=c99.
add_compile_definitions(_POSIX_C_SOURCE=200809L)

find_package(Threads REQUIRED)
# The optional layers' libraries, found here so that their targets serve
# both the layer that uses them and lib/, which links them.
if(SPLINECAST_WITH_OPENEXR)
  find_package(OpenEXR 3.1 CONFIG REQUIRED)
endif()
if(SPLINECAST_WITH_PNG)
  find_package(PNG REQUIRED)
endif()
if(SPLINECAST_SCENES)
  find_package(cJSON REQUIRED)
  if(SPLINECAST_WITH_EMBREE)
    find_package(embree 3 REQUIRED)
  endif()
endif()

include(cmake/SplinecastKernels.cmake)
add_subdirectory(core)
add_subdirectory(store)
add_subdirectory(session)
add_subdirectory(image)
if(SPLINECAST_SCENES)
  add_subdirectory(scene)
endif()
add_subdirectory(lib)
add_subdirectory(cpp)
add_subdirectory(samples)
if(SPLINECAST_CLI)
  add_subdirectory(cli)
endif()

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPLINECAST_FUZZ)
  add_subdirectory(fuzz)
endif()
