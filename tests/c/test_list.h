/* test_list.h -- the registered C unit tests (one binary, run under CTest):
 * `test_core` runs them all, `test_core NAME` runs one. */
#ifndef TEST_LIST_H
#define TEST_LIST_H

#define TEST_LIST(X)              \
    X(basis_partition_of_unity)   \
    X(basis_integral_symmetry)    \
    X(basis_continuity)           \
    X(segment_exactness)          \
    X(weights_sum_and_tau)        \
    X(constant_field_chord)       \
    X(extreme_rays)               \
    X(linear_precision_iso)       \
    X(iso_first_crossing)         \
    X(render_threads_identical)   \
    X(render_matches_single_rays) \
    X(camera_framing)             \
    X(perspective_eye_inside)     \
    X(error_paths)                \
    X(npy_round_trip)             \
    X(npy_errors)                 \
    X(custom_allocator)           \
    X(store_crc32c)               \
    X(store_round_trip)           \
    X(store_dither_unbiased)      \
    X(store_threads_identical)    \
    X(store_render_vs_direct)     \
    X(store_editable)             \
    X(store_cache_budget)         \
    X(store_damage)               \
    X(store_forged_headers)       \
    X(store_page_limit)           \
    X(store_io_create_exclusive)  \
    X(store_offsets_64bit)        \
    X(store_io_faults)            \
    X(store_bad_options)          \
    X(store_knot_plane_rays)      \
    X(store_crash_mid_write)      \
    X(npy_write_fails_cleanly)    \
    X(resource_limits)            \
    X(session_incremental_equals_full) \
    X(session_shading_incremental) \
    X(session_multiplicative_underflow) \
    X(session_brush_semantics)    \
    X(session_atomic)             \
    X(session_storeless_vs_store) \
    X(symmetry_six_axis_views)    \
    X(symmetry_oblique_group)     \
    X(symmetry_subgroup_and_refusals) \
    X(symmetry_multiview_session) \
    X(session_dirty_rectangles)   \
    X(progress_and_cancel)        \
    X(headlight_options)          \
    X(errors_in_the_callers_context) \
    X(sessions_share_a_small_store) \
    X(cpu_paths_agree)            \
    X(cpu_color_paths_agree)      \
    X(cpu_path_reported)          \
    X(out_of_memory_sweep)        \
    X(page_cache_alone)           \
    X(option_structs_grow)        \
    X(host_executor)              \
    X(kept_threads)               \
    X(session_create_progress)    \
    X(session_dirty_frames)       \
    X(session_edit_progress)      \
    X(store_render_progress)      \
    X(cell_segments_equal_walk)   \
    X(cell_render_matches_rays)   \
    X(cell_render_threads_and_fallbacks) \
    X(cell_shading_equals_rays)   \
    X(cell_bounds_brute_force)    \
    X(cell_color_equals_rays)     \
    X(fptable_weights_match_exact) \
    X(fptable_error_converges)    \
    X(table_store_sessions)       \
    X(table_store_damage)         \
    X(session_history)            \
    X(session_display_planes)     \
    X(color_render_and_session)   \
    X(poly_roots_pinned)

#define TEST_DECLARE(name) void test_##name(void);
TEST_LIST(TEST_DECLARE)
#undef TEST_DECLARE

#endif
