# The minimal core: plain C99, libc, libm and pthreads only.
add_library(splinecast_core OBJECT
  sc_context.c sc_opts.c sc_cpu.c sc_parallel.c sc_basis.c sc_volume.c sc_camera.c sc_traverse.c
  sc_iso.c sc_shade.c sc_values.c sc_cellmax.c sc_kernels.c sc_ray.c sc_render.c
  sc_cellcast_view.c
  sc_image.c sc_npy.c sc_file.c sc_fit.c sc_dtype.c sc_color.c)
target_include_directories(splinecast_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(splinecast_core PROPERTIES C_VISIBILITY_PRESET hidden)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  # Fused multiply-add in the kernels (ISO mode turns contraction off).
  target_compile_options(splinecast_core PRIVATE -ffp-contract=fast)
  # Histogram edges as products and sums, the way other tools compute them.
  set_source_files_properties(sc_values.c PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
  # The display blend as written, so that a client blending the same
  # doubles (sc_session_view_display_planes) gets the same bits.
  set_source_files_properties(sc_image.c PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
splinecast_add_objects(splinecast_core)
# The ray walk with its segment integration, the cell-major render and
# the coloured integration along a ray: one copy per instruction set.
splinecast_add_kernels(splinecast_core sc_raycast.c sc_cellcast.c sc_color_ray.c
  sc_color_cells.c)
