# The Python extension: the top-level project (library only: no CLI, no
# tests, no install rules) plus one CPython module linking it statically.
cmake_minimum_required(VERSION 3.16)
project(splinecast_python LANGUAGES C)

set(BUILD_TESTING OFF CACHE BOOL "" FORCE)
set(SPLINECAST_INSTALL OFF CACHE BOOL "" FORCE)
set(SPLINECAST_CLI OFF CACHE BOOL "" FORCE)
# Scenes when cJSON is there (Debian libcjson-dev), with Embree when that is
# (libembree-dev); without them the package has no Scene classes.
find_package(cJSON QUIET)
find_package(embree 3 QUIET)
set(SPLINECAST_SCENES ${cJSON_FOUND} CACHE BOOL "" FORCE)
set(SPLINECAST_WITH_EMBREE ${embree_FOUND} CACHE BOOL "" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. splinecast)

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/extension.cmake)
splinecast_python_extension(_splinecast)
install(TARGETS _splinecast DESTINATION splinecast)
