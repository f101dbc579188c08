# The splinecast command line tool.
add_library(splinecast_demo STATIC demo_scene.c)
target_include_directories(splinecast_demo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(splinecast_demo PUBLIC m)

add_executable(splinecast_cli main.c cli_args.c cli_interrupt.c cli_paths.c cmd_render.c render_color.c cmd_demo.c
  cmd_preprocess.c cmd_merge.c cmd_info.c cmd_sculpt.c cmd_views.c edit_script.c sculpt.c sculpt_outputs.c)
set_target_properties(splinecast_cli PROPERTIES OUTPUT_NAME splinecast)
target_link_libraries(splinecast_cli PRIVATE splinecast_demo splinecast_static)
target_sources(splinecast_cli PRIVATE cli_geometry.c)
if(TARGET splinecast_scene)
  # fit writes volume files (JSON): with the scene layer
  target_sources(splinecast_cli PRIVATE cli_scene.c cmd_fit.c)
  target_link_libraries(splinecast_cli PRIVATE splinecast_samples)
  target_compile_definitions(splinecast_cli PRIVATE SPLINECAST_HAVE_SCENES)
endif()
if(SPLINECAST_INSTALL)
  install(TARGETS splinecast_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
