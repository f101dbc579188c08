# Scenes of several placed patches: above the core, the store and
# sessions; the only layer that uses Embree (optional) and cJSON (scene
# files).
add_library(splinecast_scene OBJECT sc_scene.c sc_scene_file.c sc_scene_store.c
  sc_scene_session.c sc_scene_color.c sc_scene_session_color.c)
target_include_directories(splinecast_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/store
  ${PROJECT_SOURCE_DIR}/session)
set_target_properties(splinecast_scene PROPERTIES C_VISIBILITY_PRESET hidden)
target_link_libraries(splinecast_scene PRIVATE cjson)
if(SPLINECAST_WITH_EMBREE)
  target_link_libraries(splinecast_scene PRIVATE embree)
  target_compile_definitions(splinecast_scene PRIVATE SPLINECAST_HAVE_EMBREE)
endif()
splinecast_add_objects(splinecast_scene)
