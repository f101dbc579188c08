# C unit tests (one binary, registered list) and the Python suite, all
# under CTest.
add_executable(test_core c/test_main.c c/test_util.c c/test_core.c c/test_store.c
  c/test_session.c c/test_symmetry.c)
target_include_directories(test_core PRIVATE c ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/store
  ${PROJECT_SOURCE_DIR}/session)
target_link_libraries(test_core PRIVATE splinecast_static m)
add_test(NAME core COMMAND test_core WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME python
    COMMAND ${Python3_EXECUTABLE} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES ENVIRONMENT
    "SPLINECAST_LIB=$<TARGET_FILE:splinecast>;SPLINECAST_CLI=$<TARGET_FILE:splinecast_cli>;SPLINECAST_BUILD=${PROJECT_BINARY_DIR};SPLINECAST_SOURCE=${PROJECT_SOURCE_DIR}")
endif()

# The Python binding's own suite (scripts/test.sh pip-installs the package).
if(Python3_FOUND)
  add_test(NAME python_binding
    COMMAND ${Python3_EXECUTABLE} -m pytest -q ${PROJECT_SOURCE_DIR}/bindings/python/tests)
  set_tests_properties(python_binding PROPERTIES ENVIRONMENT
    "SPLINECAST_CLI=$<TARGET_FILE:splinecast_cli>")
endif()

# The Rust workspace's own tests (its build.rs builds this checkout's C
# library with CMake), when cargo is there.
find_program(CARGO cargo HINTS $ENV{HOME}/.cargo/bin)
if(CARGO)
  add_test(NAME rust_binding
    COMMAND ${CARGO} test --release --quiet --manifest-path ${PROJECT_SOURCE_DIR}/bindings/rust/Cargo.toml)
endif()

add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})

# Benchmarks: built, never run by the test suite.
add_executable(bench_render bench/bench_render.c)
target_include_directories(bench_render PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(bench_render PRIVATE splinecast_static splinecast_demo)
add_executable(bench_session bench/bench_session.c)
target_link_libraries(bench_session PRIVATE splinecast_static splinecast_demo)

# The fuzz harnesses on their seed corpora and on every input that once
# crashed them (fuzz/regressions), as plain programs.
foreach(h npy store script api)
  add_executable(regress_${h} ${PROJECT_SOURCE_DIR}/fuzz/fuzz_${h}.c ${PROJECT_SOURCE_DIR}/fuzz/regress_main.c)
  target_link_libraries(regress_${h} PRIVATE splinecast_static m)
  file(GLOB inputs ${PROJECT_SOURCE_DIR}/fuzz/corpus/${h}/* ${PROJECT_SOURCE_DIR}/fuzz/regressions/${h}/*)
  add_test(NAME fuzz_regress_${h} COMMAND regress_${h} ${inputs})
endforeach()
target_include_directories(regress_store PRIVATE ${PROJECT_SOURCE_DIR}/store)
target_sources(regress_script PRIVATE ${PROJECT_SOURCE_DIR}/cli/edit_script.c)
target_include_directories(regress_script PRIVATE ${PROJECT_SOURCE_DIR}/cli)
