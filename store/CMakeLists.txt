# The weight store: built on the core's internals (the cell walk, the
# segment kernels); libc, libm and pthreads only.
add_library(splinecast_store OBJECT
  sc_crc32c.c sc_io_posix.c sc_footprint.c sc_store_kernels.c sc_store_write.c
  sc_store_read.c sc_page_cache.c sc_store_render.c sc_symmetry.c sc_fptable.c
  sc_store_table.c sc_store_parts.c)
target_include_directories(splinecast_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/core)
set_target_properties(splinecast_store PROPERTIES C_VISIBILITY_PRESET hidden)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(splinecast_store PRIVATE -ffp-contract=fast)
endif()
splinecast_add_objects(splinecast_store)
# Footprints (preprocessing, storeless edits), their encoding as a page,
# and the accumulation of a page into an image: one copy per instruction
# set.  The encoding rounds w / delta + dither without contraction, so
# that every copy writes the same bytes from the same weights.
splinecast_add_kernels(splinecast_store sc_footprint_kernel.c sc_encode.c sc_accumulate.c
  sc_fptable_kernel.c)
set_source_files_properties(sc_encode.c PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
