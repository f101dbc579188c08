# The hot kernels are compiled once per instruction set and chosen at run
# time (core/sc_cpu.c): baseline x86-64, x86-64-v3 (AVX2, FMA) and
# x86-64-v4 (AVX-512).  Elsewhere (aarch64, other compilers) and in a
# SPLINECAST_NATIVE build there is one copy, "generic", built with the
# project's flags.
if(NOT SPLINECAST_NATIVE AND CMAKE_C_COMPILER_ID MATCHES "GNU|Clang"
   AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(SC_KERNEL_VARIANTS generic avx2 avx512)
  set(SC_KERNEL_FLAGS_generic "")
  set(SC_KERNEL_FLAGS_avx2 -march=x86-64-v3 -mtune=generic)
  # 256-bit vectors, as GCC tunes for AVX-512 cores: 512-bit ones lower the
  # clock on many of them, and measured 13% slower footprints here.
  set(SC_KERNEL_FLAGS_avx512 -march=x86-64-v4 -mtune=generic -mprefer-vector-width=256)
  add_compile_definitions(SC_KERNELS_MULTI)
else()
  set(SC_KERNEL_VARIANTS generic)
  set(SC_KERNEL_FLAGS_generic "")
  if(SPLINECAST_NATIVE)
    add_compile_definitions(SC_KERNELS_NATIVE)
  endif()
endif()

# The libraries gather the object libraries of every layer that goes in.
define_property(GLOBAL PROPERTY SPLINECAST_OBJECT_LIBS
  BRIEF_DOCS "object libraries that make up libsplinecast"
  FULL_DOCS "object libraries that make up libsplinecast")
# Their sources define SC_BUILDING_LIBRARY (the export macro in
# splinecast.h exports rather than imports).
function(splinecast_add_objects)
  foreach(o IN LISTS ARGN)
    target_compile_definitions(${o} PRIVATE SC_BUILDING_LIBRARY)
  endforeach()
  set_property(GLOBAL APPEND PROPERTY SPLINECAST_OBJECT_LIBS ${ARGN})
endfunction()

# splinecast_add_kernels(<layer> <source>...): one object library per
# instruction set from the same sources, with the layer's include
# directories and options; each copy defines SC_KERNEL_SUFFIX (_generic,
# _avx2, _avx512), which names the table of functions it exports.
function(splinecast_add_kernels layer)
  foreach(v IN LISTS SC_KERNEL_VARIANTS)
    set(t ${layer}_kernels_${v})
    add_library(${t} OBJECT ${ARGN})
    target_compile_definitions(${t} PRIVATE SC_KERNEL_SUFFIX=_${v})
    target_compile_options(${t} PRIVATE ${SC_KERNEL_FLAGS_${v}}
      $<TARGET_PROPERTY:${layer},COMPILE_OPTIONS>)
    target_include_directories(${t} PRIVATE $<TARGET_PROPERTY:${layer},INCLUDE_DIRECTORIES>)
    set_target_properties(${t} PROPERTIES C_VISIBILITY_PRESET hidden)
    splinecast_add_objects(${t})
  endforeach()
endfunction()
