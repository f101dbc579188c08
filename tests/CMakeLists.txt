# C unit tests (one binary, registered list) and the Python suite, all
# under CTest.
add_executable(test_core c/test_main.c c/test_util.c c/test_core.c c/test_store.c
  c/test_session.c c/test_symmetry.c c/test_surface.c c/test_cpu.c c/test_oom.c
  c/test_cache.c c/test_abi.c c/test_executor.c c/test_cells.c
  c/test_fptable.c c/test_table_store.c c/test_history.c)
target_include_directories(test_core PRIVATE c ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/store
  ${PROJECT_SOURCE_DIR}/session)
target_link_libraries(test_core PRIVATE splinecast_static m)
if(TARGET splinecast_scene)
  target_compile_definitions(test_core PRIVATE SPLINECAST_HAVE_SCENES)
endif()
# One CTest entry per registered test (ctest -R core.NAME runs one), read
# from the list the binary is built from; and the whole list again with
# the kernels forced to each instruction set of the build (SPLINECAST_CPU),
# so that every path this machine can run is tested here; a path it cannot
# run is refused, and that entry tests the refusal only.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/c/test_list.h SC_TEST_LIST)
string(REGEX MATCHALL "\n +X\\([a-z0-9_]+\\)" SC_TEST_ITEMS "${SC_TEST_LIST}")
foreach(item IN LISTS SC_TEST_ITEMS)
  string(REGEX REPLACE "[^(]*\\(([a-z0-9_]+)\\)" "\\1" name "${item}")
  add_test(NAME core.${name} COMMAND test_core ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
# A portable build: wide vector registers only in the dispatched copies.
find_program(OBJDUMP objdump)
if(OBJDUMP AND "avx2" IN_LIST SC_KERNEL_VARIANTS)
  add_test(NAME portable_objects COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/portable_objects.sh
    ${PROJECT_BINARY_DIR})
endif()
foreach(path IN LISTS SC_KERNEL_VARIANTS)
  add_test(NAME core_cpu_${path} COMMAND test_core WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(core_cpu_${path} PROPERTIES ENVIRONMENT SPLINECAST_CPU=${path})
endforeach()

# Scene stores and sessions: a program of its own, linking the scene layer.
if(TARGET splinecast_scene)
  add_executable(test_scene c/test_scene.c c/test_scene_color.c c/test_scene_session_color.c
    c/test_util.c)
  target_include_directories(test_scene PRIVATE c)
  target_link_libraries(test_scene PRIVATE splinecast_static m)
  add_test(NAME scene COMMAND test_scene)
endif()

find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME python
    COMMAND ${Python3_EXECUTABLE} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES ENVIRONMENT
    "SPLINECAST_LIB=$<TARGET_FILE:splinecast>;SPLINECAST_CLI=$<TARGET_FILE:splinecast_cli>;SPLINECAST_BUILD=${PROJECT_BINARY_DIR};SPLINECAST_SOURCE=${PROJECT_SOURCE_DIR};PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()

# The Python binding's own suite, on the package as this tree builds it:
# the extension is built here into python/splinecast beside a copy of the
# package's Python files, and the tests import that (conftest.py checks),
# never a copy pip installed earlier.
find_package(Python COMPONENTS Interpreter Development.Module)
set(SC_PYPKG ${PROJECT_BINARY_DIR}/python)
if(Python_Development.Module_FOUND)
  include(${PROJECT_SOURCE_DIR}/bindings/python/extension.cmake)
  splinecast_python_extension(splinecast_pyext)
  set_target_properties(splinecast_pyext PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${SC_PYPKG}/splinecast)
  # The Python files follow their sources at every build, not only when
  # the extension relinks.
  set(SC_PYSRC ${PROJECT_SOURCE_DIR}/bindings/python/src/splinecast)
  file(GLOB_RECURSE SC_PYFILES RELATIVE ${SC_PYSRC} CONFIGURE_DEPENDS
    ${SC_PYSRC}/*.py ${SC_PYSRC}/*.html ${SC_PYSRC}/*.js ${SC_PYSRC}/*.css)
  set(SC_PYOUT "")
  foreach(f IN LISTS SC_PYFILES)
    add_custom_command(OUTPUT ${SC_PYPKG}/splinecast/${f}
      COMMAND ${CMAKE_COMMAND} -E copy ${SC_PYSRC}/${f} ${SC_PYPKG}/splinecast/${f}
      DEPENDS ${SC_PYSRC}/${f})
    list(APPEND SC_PYOUT ${SC_PYPKG}/splinecast/${f})
  endforeach()
  add_custom_target(splinecast_pyfiles ALL DEPENDS ${SC_PYOUT})
  add_test(NAME python_binding
    COMMAND ${Python_EXECUTABLE} -m pytest -q ${PROJECT_SOURCE_DIR}/bindings/python/tests)
  set_tests_properties(python_binding PROPERTIES ENVIRONMENT
    "SPLINECAST_CLI=$<TARGET_FILE:splinecast_cli>;PYTHONPATH=${SC_PYPKG};SPLINECAST_PYPKG=${SC_PYPKG}")
endif()

# The Rust workspace's own tests (its build.rs builds this checkout's C
# library with CMake), when cargo is there.
find_program(CARGO cargo HINTS $ENV{HOME}/.cargo/bin)
if(CARGO)
  # with scenes (and Embree) when this build has them
  set(rust_features "")
  if(TARGET splinecast_scene)
    set(rust_features --features scenes)
    if(SPLINECAST_WITH_EMBREE)
      set(rust_features --features embree)
    endif()
  endif()
  add_test(NAME rust_binding
    COMMAND ${CARGO} test --release --quiet ${rust_features}
      --manifest-path ${PROJECT_SOURCE_DIR}/bindings/rust/Cargo.toml)
  set(SC_LAYOUT_CARGO --cargo ${CARGO})
  # `cargo package` of both crates, each built from its .crate alone (the
  # -sys crate with the C sources packaged in it)
  add_test(NAME rust_package COMMAND bash ${PROJECT_SOURCE_DIR}/bindings/rust/package.sh)
  set_tests_properties(rust_package PROPERTIES ENVIRONMENT "CARGO=${CARGO}")
  # feature `native`: the crate builds the library for this CPU
  add_test(NAME rust_native
    COMMAND ${CARGO} test --release --quiet --features native --test version
      --manifest-path ${PROJECT_SOURCE_DIR}/bindings/rust/Cargo.toml)
  set_tests_properties(rust_native PROPERTIES ENVIRONMENT
    "CARGO_TARGET_DIR=${CMAKE_CURRENT_BINARY_DIR}/rust-native-target")
  # the install test runs the crate's tests against the installed copy too
  string(REPLACE ";" " " SC_RUST_FEATURES "${rust_features}")
  set(SC_INSTALL_ENV "CARGO=${CARGO}" "SC_RUST_FEATURES=${SC_RUST_FEATURES}")
endif()

# Stiff and extreme cases against independent references (docs/stability.md
# is regenerated by the same script; here it writes a scratch copy).
if(Python3_FOUND)
  add_test(NAME stability COMMAND ${Python3_EXECUTABLE}
    ${PROJECT_SOURCE_DIR}/tests/stability/stability.py --out ${CMAKE_CURRENT_BINARY_DIR}/stability.md)
  set_tests_properties(stability PROPERTIES ENVIRONMENT
    "SPLINECAST_LIB=$<TARGET_FILE:splinecast>;PYTHONPATH=${SC_PYPKG};SPLINECAST_PYPKG=${SC_PYPKG}")
endif()

add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
if(SC_INSTALL_ENV)
  set_tests_properties(install PROPERTIES ENVIRONMENT "${SC_INSTALL_ENV}")
endif()

# Benchmarks: built, never run by the test suite.
add_executable(bench_render bench/bench_render.c)
target_include_directories(bench_render PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(bench_render PRIVATE splinecast_static splinecast_demo)
add_executable(bench_color_cells bench/bench_color_cells.c)
target_include_directories(bench_color_cells PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(bench_color_cells PRIVATE splinecast_static splinecast_demo)
add_executable(bench_session bench/bench_session.c)
target_link_libraries(bench_session PRIVATE splinecast_static splinecast_demo)
add_executable(bench_table bench/bench_table.c)
target_include_directories(bench_table PRIVATE ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/store)
target_link_libraries(bench_table PRIVATE splinecast_static splinecast_demo)

# The fuzz harnesses on their seed corpora and on every input that once
# crashed them (fuzz/regressions), as plain programs.
foreach(h npy store script api manifest color)
  add_executable(regress_${h} ${PROJECT_SOURCE_DIR}/fuzz/fuzz_${h}.c ${PROJECT_SOURCE_DIR}/fuzz/regress_main.c)
  target_link_libraries(regress_${h} PRIVATE splinecast_static m)
  file(GLOB inputs ${PROJECT_SOURCE_DIR}/fuzz/corpus/${h}/* ${PROJECT_SOURCE_DIR}/fuzz/regressions/${h}/*)
  add_test(NAME fuzz_regress_${h} COMMAND regress_${h} ${inputs})
endforeach()
target_include_directories(regress_color PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_include_directories(regress_store PRIVATE ${PROJECT_SOURCE_DIR}/store)
target_include_directories(regress_manifest PRIVATE ${PROJECT_SOURCE_DIR}/store)
target_sources(regress_script PRIVATE ${PROJECT_SOURCE_DIR}/cli/edit_script.c)
target_include_directories(regress_script PRIVATE ${PROJECT_SOURCE_DIR}/cli)
if(TARGET splinecast_scene)
  add_executable(regress_scene ${PROJECT_SOURCE_DIR}/fuzz/fuzz_scene.c ${PROJECT_SOURCE_DIR}/fuzz/regress_main.c)
  target_link_libraries(regress_scene PRIVATE splinecast_static m)
  file(GLOB inputs ${PROJECT_SOURCE_DIR}/fuzz/corpus/scene/* ${PROJECT_SOURCE_DIR}/fuzz/regressions/scene/*)
  add_test(NAME fuzz_regress_scene COMMAND regress_scene ${inputs})
  add_executable(regress_scene_store ${PROJECT_SOURCE_DIR}/fuzz/fuzz_scene_store.c
    ${PROJECT_SOURCE_DIR}/fuzz/regress_main.c)
  target_link_libraries(regress_scene_store PRIVATE splinecast_static m)
  target_include_directories(regress_scene_store PRIVATE ${PROJECT_SOURCE_DIR}/store)
  file(GLOB inputs ${PROJECT_SOURCE_DIR}/fuzz/corpus/scene_store/*
    ${PROJECT_SOURCE_DIR}/fuzz/regressions/scene_store/*)
  add_test(NAME fuzz_regress_scene_store COMMAND regress_scene_store ${inputs})
endif()
if(TARGET splinecast_scene)
  add_executable(bench_scene bench/bench_scene.c)
  target_include_directories(bench_scene PRIVATE ${PROJECT_SOURCE_DIR}/core)
  target_link_libraries(bench_scene PRIVATE splinecast_static splinecast_demo m)
endif()

# The structs the Rust FFI and the ctypes helper mirror have the header's
# layout (a C and a Rust program generated from their declarations).
if(Python3_FOUND)
  set(SC_LAYOUT_ARGS ${SC_LAYOUT_CARGO})
  if(TARGET splinecast_scene)
    list(APPEND SC_LAYOUT_ARGS --scenes)
  endif()
  add_test(NAME layout COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.py
    ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${SC_LAYOUT_ARGS})
  set_tests_properties(layout PROPERTIES ENVIRONMENT "SPLINECAST_LIB=$<TARGET_FILE:splinecast>")
endif()
