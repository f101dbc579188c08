# Scenes of several placed patches: above the core; the only layer that
# uses Embree (optional) and cJSON (scene files).
add_library(splinecast_scene STATIC sc_scene.c sc_scene_file.c sc_scene_store.c
  sc_scene_session.c)
target_include_directories(splinecast_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/store
  ${PROJECT_SOURCE_DIR}/session)
target_link_libraries(splinecast_scene PUBLIC splinecast_static)
find_package(cJSON REQUIRED)
target_link_libraries(splinecast_scene PRIVATE cjson)
if(SPLINECAST_WITH_EMBREE)
  find_package(embree 3 REQUIRED)
  target_link_libraries(splinecast_scene PRIVATE embree)
  target_compile_definitions(splinecast_scene PRIVATE SPLINECAST_HAVE_EMBREE)
endif()
