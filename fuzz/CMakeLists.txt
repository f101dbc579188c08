# libFuzzer harnesses (clang only): configure a separate build with
#   CC=clang cmake -S . -B build-fuzz -DSPLINECAST_FUZZ=ON
# (scripts/fuzz.sh does it and runs each harness on its corpus).
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SPLINECAST_FUZZ needs clang (libFuzzer)")
endif()
foreach(h npy store script api)
  add_executable(fuzz_${h} fuzz_${h}.c)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${h} PRIVATE splinecast_static)
endforeach()
target_include_directories(fuzz_store PRIVATE ${PROJECT_SOURCE_DIR}/store)
target_sources(fuzz_script PRIVATE ${PROJECT_SOURCE_DIR}/cli/edit_script.c)
target_include_directories(fuzz_script PRIVATE ${PROJECT_SOURCE_DIR}/cli)
if(TARGET splinecast_scene)
  add_executable(fuzz_scene fuzz_scene.c)
  target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_scene PRIVATE splinecast_scene splinecast_static)
endif()
