# libsplinecast, shared and static: every layer's object library
# (core, store, session, image, and scene when SPLINECAST_SCENES), the
# libraries that the enabled file formats and scenes need, the install
# rules, the CMake package and the pkg-config files.
get_property(SC_OBJECT_LIBS GLOBAL PROPERTY SPLINECAST_OBJECT_LIBS)
set(SC_OBJECTS "")
foreach(o IN LISTS SC_OBJECT_LIBS)
  list(APPEND SC_OBJECTS $<TARGET_OBJECTS:${o}>)
endforeach()

# What the enabled layers link, and the same for pkg-config and the
# CMake package (find_dependency in splinecastConfig.cmake).
set(SC_DEPS Threads::Threads m)
set(SC_PC_REQUIRES "")
set(SC_FIND_DEPS "find_dependency(Threads)\n")
if(SPLINECAST_WITH_OPENEXR)
  list(APPEND SC_DEPS OpenEXR::OpenEXRCore)
  string(APPEND SC_PC_REQUIRES " OpenEXR")
  string(APPEND SC_FIND_DEPS "find_dependency(OpenEXR 3.1 CONFIG)\n")
endif()
if(SPLINECAST_WITH_PNG)
  list(APPEND SC_DEPS PNG::PNG)
  string(APPEND SC_PC_REQUIRES " libpng")
  string(APPEND SC_FIND_DEPS "find_dependency(PNG)\n")
endif()
if(SPLINECAST_SCENES)
  list(APPEND SC_DEPS cjson)
  string(APPEND SC_PC_REQUIRES " libcjson")
  string(APPEND SC_FIND_DEPS "find_dependency(cJSON)\n")
  if(SPLINECAST_WITH_EMBREE)
    list(APPEND SC_DEPS embree)
    string(APPEND SC_FIND_DEPS "find_dependency(embree 3)\n")
    set(SC_PC_EMBREE "-lembree3")
  endif()
endif()

add_library(splinecast SHARED ${SC_OBJECTS})
add_library(splinecast_static STATIC ${SC_OBJECTS})
set_target_properties(splinecast_static PROPERTIES OUTPUT_NAME splinecast)
set_target_properties(splinecast PROPERTIES VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
target_compile_definitions(splinecast INTERFACE SC_SHARED)
set(SC_PUBLIC_HEADER_DIRS ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/store
  ${PROJECT_SOURCE_DIR}/session ${PROJECT_SOURCE_DIR}/image)
if(SPLINECAST_SCENES)
  list(APPEND SC_PUBLIC_HEADER_DIRS ${PROJECT_SOURCE_DIR}/scene)
endif()
foreach(t splinecast splinecast_static)
  target_include_directories(${t} PUBLIC
    "$<BUILD_INTERFACE:${SC_PUBLIC_HEADER_DIRS}>"
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(splinecast PRIVATE ${SC_DEPS})
target_link_libraries(splinecast_static PUBLIC ${SC_DEPS})
add_library(splinecast::splinecast ALIAS splinecast)
add_library(splinecast::splinecast_static ALIAS splinecast_static)

if(SPLINECAST_INSTALL)
  set(SC_HEADERS ${PROJECT_SOURCE_DIR}/core/splinecast.h ${PROJECT_SOURCE_DIR}/core/splinecast_fit.h
    ${PROJECT_SOURCE_DIR}/core/splinecast_color.h
    ${PROJECT_SOURCE_DIR}/store/splinecast_store.h ${PROJECT_SOURCE_DIR}/session/splinecast_session.h
    ${PROJECT_SOURCE_DIR}/image/splinecast_image.h)
  if(SPLINECAST_SCENES)
    list(APPEND SC_HEADERS ${PROJECT_SOURCE_DIR}/scene/splinecast_scene.h)
  endif()
  install(FILES ${SC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS splinecast splinecast_static EXPORT splinecastTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT splinecastTargets NAMESPACE splinecast::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/splinecast)
  include(CMakePackageConfigHelpers)
  set(SPLINECAST_HAS_SCENES ${SPLINECAST_SCENES})
  set(SPLINECAST_HAS_OPENEXR ${SPLINECAST_WITH_OPENEXR})
  set(SPLINECAST_HAS_PNG ${SPLINECAST_WITH_PNG})
  configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/splinecastConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/splinecastConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/splinecast)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/splinecastConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/splinecastConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/splinecastConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/splinecast)
  # pkg-config files that find the prefix from where they are installed,
  # for any libdir layout (lib, lib64, lib/x86_64-linux-gnu) and DESTDIR:
  # the path from libdir/pkgconfig back up to the prefix, worked out here.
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
  string(STRIP "${SC_PC_REQUIRES}" SC_PC_REQUIRES)
  foreach(pc splinecast splinecast-static)
    configure_file(${CMAKE_CURRENT_SOURCE_DIR}/${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc @ONLY)
    install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
  endforeach()
endif()
