# The CPython extension _splinecast from this tree's libraries: used by the
# package build (bindings/python/CMakeLists.txt, scikit-build-core) and by
# the main build, which puts a runnable copy of the package in
# ${CMAKE_BINARY_DIR}/python so that the tests import what this tree builds.
function(splinecast_python_extension target)
  python_add_library(${target} MODULE WITH_SOABI
    ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/src/splinecast/_splinecast.c)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME _splinecast)
  target_link_libraries(${target} PRIVATE splinecast_samples splinecast_static)
  if(TARGET splinecast_scene)
    target_compile_definitions(${target} PRIVATE SPLINECAST_HAVE_SCENES)
  endif()
endfunction()
