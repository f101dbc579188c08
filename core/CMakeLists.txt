# The minimal core: plain C99, libc, libm and pthreads only.
set(SC_CORE_SOURCES
  sc_context.c sc_basis.c sc_volume.c sc_camera.c sc_traverse.c
  sc_iso.c sc_shade.c sc_values.c sc_raycast.c sc_ray.c sc_render.c sc_image.c sc_npy.c sc_file.c sc_fit.c
  sc_dtype.c)

# The weight store (../store) builds on the core's internals (the cell
# walk, the segment kernels) and so ships in the same library, behind its
# own header; it too needs only libc, libm and pthreads.
set(SC_STORE_DIR ${PROJECT_SOURCE_DIR}/store)
set(SC_STORE_SOURCES
  ${SC_STORE_DIR}/sc_crc32c.c ${SC_STORE_DIR}/sc_io_posix.c ${SC_STORE_DIR}/sc_footprint.c
  ${SC_STORE_DIR}/sc_store_write.c ${SC_STORE_DIR}/sc_store_read.c
  ${SC_STORE_DIR}/sc_page_cache.c ${SC_STORE_DIR}/sc_store_render.c
  ${SC_STORE_DIR}/sc_symmetry.c)

# Sessions (../session): the incremental updater on top of the store.
set(SC_SESSION_DIR ${PROJECT_SOURCE_DIR}/session)
set(SC_SESSION_SOURCES
  ${SC_SESSION_DIR}/sc_session.c ${SC_SESSION_DIR}/sc_brush.c ${SC_SESSION_DIR}/sc_reshade.c)

add_library(splinecast_objects OBJECT ${SC_CORE_SOURCES} ${SC_STORE_SOURCES} ${SC_SESSION_SOURCES})
target_include_directories(splinecast_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${SC_STORE_DIR}>
  $<BUILD_INTERFACE:${SC_SESSION_DIR}>)
set_target_properties(splinecast_objects PROPERTIES C_VISIBILITY_PRESET hidden)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  # Fused multiply-add in the kernels (ISO mode turns contraction off).
  target_compile_options(splinecast_objects PRIVATE -ffp-contract=fast)
  # Histogram edges as products and sums, the way other tools compute them.
  set_source_files_properties(sc_values.c PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()

add_library(splinecast SHARED $<TARGET_OBJECTS:splinecast_objects>)
add_library(splinecast_static STATIC $<TARGET_OBJECTS:splinecast_objects>)
set_target_properties(splinecast_static PROPERTIES OUTPUT_NAME splinecast)
set_target_properties(splinecast PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
foreach(t splinecast splinecast_static)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
    $<BUILD_INTERFACE:${SC_STORE_DIR}>
    $<BUILD_INTERFACE:${SC_SESSION_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${t} PUBLIC Threads::Threads m)
endforeach()
add_library(splinecast::splinecast ALIAS splinecast)
add_library(splinecast::splinecast_static ALIAS splinecast_static)

if(SPLINECAST_INSTALL)
install(FILES splinecast.h splinecast_fit.h ${SC_STORE_DIR}/splinecast_store.h
  ${SC_SESSION_DIR}/splinecast_session.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS splinecast splinecast_static EXPORT splinecastTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT splinecastTargets NAMESPACE splinecast::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/splinecast)
include(CMakePackageConfigHelpers)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/splinecastConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/splinecastConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/splinecast)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/splinecastConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/splinecastConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/splinecastConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/splinecast)
# pkg-config files that find the prefix from where they are installed, for
# any libdir layout (lib, lib64, lib/x86_64-linux-gnu) and DESTDIR: the path
# from libdir/pkgconfig back up to the prefix, worked out here.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(SC_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(SC_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
else()
  file(RELATIVE_PATH SC_PC_UP "/root/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/root")
  string(REGEX REPLACE "/$" "" SC_PC_UP "${SC_PC_UP}")
  set(SC_PC_PREFIX "\${pcfiledir}/${SC_PC_UP}")
  set(SC_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(SC_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
else()
  set(SC_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
foreach(pc splinecast splinecast-static)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()
endif()
