# Sessions: the incremental updater on top of the store.
add_library(splinecast_session OBJECT sc_session.c sc_brush.c sc_reshade.c sc_history.c sc_session_color.c)
target_include_directories(splinecast_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/store ${PROJECT_SOURCE_DIR}/core)
set_target_properties(splinecast_session PROPERTIES C_VISIBILITY_PRESET hidden)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(splinecast_session PRIVATE -ffp-contract=fast)
endif()
splinecast_add_objects(splinecast_session)
