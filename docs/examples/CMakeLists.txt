# Builds the example host against an installed splinecast:
#   cmake -S docs/examples -B build-host -DCMAKE_PREFIX_PATH=/install/prefix
cmake_minimum_required(VERSION 3.16)
project(splinecast_host C CXX)
find_package(splinecast REQUIRED)
add_executable(host host.c)
target_link_libraries(host PRIVATE splinecast::splinecast)
add_executable(host_static host.c)
target_link_libraries(host_static PRIVATE splinecast::splinecast_static)
# Scenes and OpenEXR output, when the installed copy has them.
if(splinecast_HAS_SCENES AND splinecast_HAS_OPENEXR)
  add_executable(host_scene host_scene.c)
  target_link_libraries(host_scene PRIVATE splinecast::splinecast)
  add_executable(host_scene_static host_scene.c)
  target_link_libraries(host_scene_static PRIVATE splinecast::splinecast_static)
endif()
# A threaded C++ host through splinecast.hpp: one store, a context and a
# session a thread.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Threads REQUIRED)
add_executable(host_threads host_threads.cpp)
target_compile_options(host_threads PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(host_threads PRIVATE splinecast::splinecast Threads::Threads)
