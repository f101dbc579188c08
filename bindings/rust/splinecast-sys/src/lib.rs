//! Raw FFI to the splinecast C library: the declarations of `splinecast.h`,
//! `splinecast_store.h`, `splinecast_session.h` and `splinecast_image.h`
//! that the safe crate uses, written by hand (layouts mirror the headers
//! field for field). See those headers for every contract.
#![allow(non_camel_case_types)]

use std::os::raw::{c_char, c_double, c_int, c_uint, c_void};

pub type sc_status = c_int;
pub const SC_OK: sc_status = 0;
pub const SC_INVALID_ARGUMENT: sc_status = 1;
pub const SC_RANGE: sc_status = 3;
pub const SC_CANCELLED: sc_status = 6;

#[repr(C)]
pub struct sc_context {
    _p: [u8; 0],
}
#[repr(C)]
pub struct sc_volume {
    _p: [u8; 0],
}
#[repr(C)]
pub struct sc_camera {
    _p: [u8; 0],
}
#[repr(C)]
pub struct sc_image {
    _p: [u8; 0],
}
#[repr(C)]
pub struct sc_store {
    _p: [u8; 0],
}
#[repr(C)]
pub struct sc_session {
    _p: [u8; 0],
}
#[repr(C)]
pub struct sc_io {
    _p: [u8; 0],
}

pub type sc_progress_fn = Option<unsafe extern "C" fn(*mut c_void, c_double) -> c_int>;

#[repr(C)]
#[derive(Clone, Copy)]
pub struct sc_volume_desc {
    pub dims: [i32; 3],
    pub order: [i32; 3],
    pub domain: c_int,
    pub placement: [c_double; 12],
    pub coeffs: *const c_double,
    pub copy_coeffs: c_int,
}

pub const SC_ORTHOGRAPHIC: c_int = 0;
pub const SC_PERSPECTIVE: c_int = 1;
pub const SC_CAMERA_HAS_UP: c_uint = 1;
pub const SC_CAMERA_HAS_CENTER: c_uint = 2;
pub const SC_CAMERA_HAS_PIXEL_SIZE: c_uint = 4;
pub const SC_CAMERA_HAS_TARGET: c_uint = 8;

#[repr(C)]
#[derive(Clone, Copy)]
pub struct sc_camera_desc {
    pub projection: c_int,
    pub width: i32,
    pub height: i32,
    pub flags: c_uint,
    pub dir: [c_double; 3],
    pub up: [c_double; 3],
    pub center: [c_double; 3],
    pub pixel_size: c_double,
    pub eye: [c_double; 3],
    pub target: [c_double; 3],
    pub fovy_deg: c_double,
    pub frame_lo: [c_double; 3],
    pub frame_hi: [c_double; 3],
    pub zoom: c_double,
}

#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct sc_camera_info {
    pub projection: c_int,
    pub width: i32,
    pub height: i32,
    pub dir: [c_double; 3],
    pub right: [c_double; 3],
    pub upv: [c_double; 3],
    pub center: [c_double; 3],
    pub eye: [c_double; 3],
    pub pixel_size: c_double,
    pub half_diagonal: c_double,
    pub fovy_deg: c_double,
}

#[repr(C)]
pub struct sc_render_opts {
    /// the struct's size, set by the init function (the C header's rule for
    /// option structs that grow)
    pub size: usize,
    pub threads: c_int,
    pub shading: c_int,
    pub surface: sc_surface,
    pub extremum: c_int,
    pub progress: sc_progress_fn,
    pub progress_user: *mut c_void,
}

#[repr(C)]
pub struct sc_preprocess_opts {
    /// the struct's size, set by the init function (the C header's rule for
    /// option structs that grow)
    pub size: usize,
    pub bits: c_int,
    pub bound: c_int,
    pub seed: u64,
    pub threads: c_int,
    pub brick: c_int,
    pub has_editable: c_int,
    pub editable_lo: [i32; 3],
    pub editable_hi: [i32; 3],
    pub mem_budget: usize,
    pub io: *const sc_io,
    pub page_base: u64,
    pub progress: sc_progress_fn,
    pub progress_user: *mut c_void,
    /// SC_FOOTPRINTS_AUTO (0), _PAGES (1) or _TABLE (2)
    pub footprints: c_int,
    pub table_nodes: c_int,
    /// part shard_index (1..shard_count) of shard_count; 0, 0: the store
    pub shard_index: c_int,
    pub shard_count: c_int,
}

#[repr(C)]
pub struct sc_store_merge_opts {
    /// the struct's size, set by the init function (the C header's rule for
    /// option structs that grow)
    pub size: usize,
    pub manifest: c_int,
    pub io: *const sc_io,
}

pub const SC_FOOTPRINTS_AUTO: c_int = 0;
pub const SC_FOOTPRINTS_PAGES: c_int = 1;
pub const SC_FOOTPRINTS_TABLE: c_int = 2;
pub const SC_TABLE_NONE: c_int = 0;
pub const SC_TABLE_GRID: c_int = 1;
pub const SC_TABLE_AXIS: c_int = 2;

/// A footprint table (splinecast_store.h, sc_table_info).
#[repr(C)]
#[derive(Clone, Copy, Default, Debug)]
pub struct sc_table_info {
    pub kind: c_int,
    pub nodes: c_int,
    pub taps: c_int,
    pub max_weight: c_double,
    pub max_error: c_double,
    pub rms_error: c_double,
    pub footprint: [c_double; 2],
    pub bytes: u64,
    pub interior: u64,
    pub boundary: u64,
}

#[repr(C)]
pub struct sc_store_open_opts {
    /// the struct's size, set by the init function (the C header's rule for
    /// option structs that grow)
    pub size: usize,
    pub mem_budget: usize,
    pub io: *const sc_io,
}

pub const SC_STORE_HIST_BINS: usize = 32;

#[repr(C)]
#[derive(Clone, Copy)]
pub struct sc_store_info {
    pub version: u32,
    pub dims: [i32; 3],
    pub orders: [i32; 3],
    pub domain: c_int,
    pub placement: [c_double; 12],
    pub camera: sc_camera_info,
    pub bits: c_int,
    pub bound: c_int,
    pub seed: u64,
    pub brick: [i32; 3],
    pub editable_lo: [i32; 3],
    pub editable_hi: [i32; 3],
    pub has_base: c_int,
    pub pages: [i32; 3],
    pub page_count: u64,
    pub entries: u64,
    pub coefficients: u64,
    pub file_bytes: u64,
    pub weight_bytes: u64,
    pub index_bytes: u64,
    pub paper_bound: c_double,
    pub max_weight: c_double,
    pub hist: [u64; SC_STORE_HIST_BINS],
}

#[repr(C)]
#[derive(Clone, Copy, Default)]
pub struct sc_store_entry {
    pub col: i32,
    pub row: i32,
    pub qv: u32,
    pub weight: c_double,
}

#[repr(C)]
#[derive(Clone, Copy, Default)]
pub struct sc_view_map {
    pub perm: [i8; 3],
    pub sign: [i8; 3],
    pub reversed: c_int,
}

#[repr(C)]
pub struct sc_store_render_opts {
    /// the struct's size, set by the init function (the C header's rule for
    /// option structs that grow)
    pub size: usize,
    pub threads: c_int,
    pub map: *const sc_view_map,
    pub progress: sc_progress_fn,
    pub progress_user: *mut c_void,
}

#[repr(C)]
pub struct sc_session_opts {
    /// the struct's size, set by the init function (the C header's rule for
    /// option structs that grow)
    pub size: usize,
    pub mode: c_int,
    pub sigma: c_double,
    pub shading: c_int,
    pub surface: sc_surface,
    pub threads: c_int,
    pub progress: sc_progress_fn,
    pub progress_user: *mut c_void,
    /// nodes a pixel of a storeless orthographic view's footprint table (0
    /// the default, -1 none: every footprint integrated exactly)
    pub table_nodes: c_int,
}

/// The iso-surface and its lighting (docs/shading.md).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct sc_surface {
    pub iso: c_double,
    pub below: c_int,
    pub caps: c_int,
    pub headlight: c_int,
    pub light: [c_double; 3],
    pub ambient: c_double,
    pub diffuse: c_double,
    pub specular: c_double,
    pub shininess: c_double,
    pub two_sided: c_int,
}

/// How display values are made (docs/shading.md).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct sc_display {
    pub sigma: c_double,
    pub blend: c_double,
    pub window: [c_double; 2],
    pub color: [c_double; 3],
}

pub const SC_EXTREMUM_NONE: c_int = 0;
pub const SC_EXTREMUM_MAX: c_int = 1;
pub const SC_EXTREMUM_MIN: c_int = -1;

#[repr(C)]
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq)]
pub struct sc_rect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

pub const SC_EDIT_SET: c_int = 0;
pub const SC_EDIT_ADD: c_int = 1;

#[repr(C)]
#[derive(Clone, Copy)]
pub struct sc_edit {
    pub op: c_int,
    pub i: i32,
    pub j: i32,
    pub k: i32,
    pub value: c_double,
}

#[repr(C)]
#[derive(Clone, Copy)]
pub struct sc_brush {
    pub op: c_int,
    pub center: [c_double; 3],
    pub radius: c_double,
    pub amount: c_double,
}

#[repr(C)]
#[derive(Clone, Copy, Default, Debug)]
pub struct sc_session_stats {
    pub edits: u64,
    pub coefficients: u64,
    pub entries: u64,
    pub recast: u64,
}

#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct sc_transfer {
    pub n: i32,
    pub q: *const c_double,
    pub rgb: *const c_double,
    pub opacity: c_double,
}

#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct sc_color_opts {
    /// the struct's size, set by the init function
    pub size: usize,
    pub threads: c_int,
    pub sigma: c_double,
    pub tol: c_double,
    pub background: [c_double; 3],
    pub transfer: *const sc_transfer,
    pub color: [*const sc_volume; 3],
    pub max_pieces: i64,
    pub progress: sc_progress_fn,
    pub progress_user: *mut c_void,
}

#[repr(C)]
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq)]
pub struct sc_history_info {
    pub undo_steps: i64,
    pub redo_steps: i64,
    pub bytes: usize,
    pub max_bytes: usize,
}

extern "C" {
    pub fn sc_status_string(status: sc_status) -> *const c_char;
    pub fn sc_context_create(allocator: *const c_void) -> *mut sc_context;
    pub fn sc_context_destroy(ctx: *mut sc_context);
    pub fn sc_context_error(ctx: *mut sc_context, message: *mut *const c_char) -> sc_status;

    pub fn sc_volume_desc_init(desc: *mut sc_volume_desc);
    pub fn sc_volume_create(ctx: *mut sc_context, desc: *const sc_volume_desc,
                            out: *mut *mut sc_volume) -> sc_status;
    pub fn sc_volume_destroy(vol: *mut sc_volume);
    pub fn sc_volume_get_desc(vol: *const sc_volume, desc: *mut sc_volume_desc);

    pub fn sc_camera_desc_init(desc: *mut sc_camera_desc, width: i32, height: i32);
    pub fn sc_camera_desc_axis(desc: *mut sc_camera_desc, axis: *const c_char) -> sc_status;
    pub fn sc_camera_create(ctx: *mut sc_context, desc: *const sc_camera_desc,
                            framing: *const sc_volume, out: *mut *mut sc_camera) -> sc_status;
    pub fn sc_camera_destroy(cam: *mut sc_camera);
    pub fn sc_camera_get_info(cam: *const sc_camera, info: *mut sc_camera_info);

    pub fn sc_image_create(ctx: *mut sc_context, width: i32, height: i32,
                           out: *mut *mut sc_image) -> sc_status;
    pub fn sc_image_destroy(img: *mut sc_image);
    pub fn sc_image_tau(img: *mut sc_image) -> *mut c_double;
    pub fn sc_image_alpha(img: *mut sc_image) -> *mut c_double;
    pub fn sc_image_z(img: *mut sc_image) -> *mut c_double;
    pub fn sc_image_normal(img: *mut sc_image) -> *mut c_double;
    pub fn sc_image_shade(img: *mut sc_image) -> *mut c_double;
    pub fn sc_image_extremum(img: *mut sc_image) -> *mut c_double;
    pub fn sc_image_extremum_s(img: *mut sc_image) -> *mut c_double;
    pub fn sc_image_has_extremum(img: *const sc_image) -> c_int;
    pub fn sc_display_init(display: *mut sc_display);
    pub fn sc_image_display(img: *const sc_image, display: *const sc_display, t: *mut f32,
                            y: *mut f32, rgb: *mut f32);
    pub fn sc_surface_init(surface: *mut sc_surface);
    pub fn sc_otsu_threshold(ctx: *mut sc_context, values: *const c_double, n: usize,
                             threshold: *mut c_double) -> sc_status;

    pub fn sc_version_number() -> c_int;
    pub fn sc_version_string() -> *const c_char;
    pub fn sc_cpu_path() -> *const c_char;
    pub fn sc_cpu_status(message: *mut *const c_char) -> sc_status;
    pub fn sc_render_opts_init_sized(opts: *mut sc_render_opts, size: usize);
    pub fn sc_render(vol: *const sc_volume, cam: *const sc_camera, opts: *const sc_render_opts,
                     img: *mut sc_image) -> sc_status;

    pub fn sc_npy_read(ctx: *mut sc_context, path: *const c_char, data: *mut *mut c_double,
                       dims: *mut i64) -> sc_status;
    pub fn sc_npy_write(ctx: *mut sc_context, path: *const c_char, data: *const c_double,
                        ndim: c_int, dims: *const i64) -> sc_status;
    pub fn sc_free(ctx: *mut sc_context, ptr: *mut c_void);

    pub fn sc_image_write_exr(ctx: *mut sc_context, img: *mut sc_image, path: *const c_char,
                              display: *const sc_display) -> sc_status;

    pub fn sc_preprocess_opts_init_sized(opts: *mut sc_preprocess_opts, size: usize);
    pub fn sc_preprocess(vol: *const sc_volume, cam: *const sc_camera, path: *const c_char,
                         opts: *const sc_preprocess_opts) -> sc_status;
    pub fn sc_store_open_opts_init_sized(opts: *mut sc_store_open_opts, size: usize);
    pub fn sc_store_merge_opts_init_sized(opts: *mut sc_store_merge_opts, size: usize);
    pub fn sc_store_merge(ctx: *mut sc_context, parts: *const *const c_char, nparts: c_int,
                          out: *const c_char, opts: *const sc_store_merge_opts) -> sc_status;
    pub fn sc_preprocess_shard_pages(vol: *const sc_volume, cam: *const sc_camera,
                                     opts: *const sc_preprocess_opts, shard_index: c_int,
                                     shard_count: c_int, first: *mut u64, count: *mut u64)
                                     -> sc_status;
    pub fn sc_store_render_pages(store: *mut sc_store, coeffs: *const c_double, first: u64,
                                 count: u64, with_base: c_int, threads: c_int,
                                 tau: *mut c_double, alpha: *mut c_double) -> sc_status;
    pub fn sc_store_open(ctx: *mut sc_context, path: *const c_char,
                         opts: *const sc_store_open_opts, out: *mut *mut sc_store) -> sc_status;
    pub fn sc_store_close(store: *mut sc_store);
    pub fn sc_store_get_info(store: *const sc_store, info: *mut sc_store_info);
    pub fn sc_store_table_info(store: *const sc_store, info: *mut sc_table_info) -> sc_status;
    pub fn sc_store_render(store: *mut sc_store, coeffs: *const c_double, threads: c_int,
                           img: *mut sc_image) -> sc_status;
    pub fn sc_store_render_view(store: *mut sc_store, map: *const sc_view_map,
                                coeffs: *const c_double, threads: c_int,
                                img: *mut sc_image) -> sc_status;
    pub fn sc_store_render_opts_init_sized(opts: *mut sc_store_render_opts, size: usize);
    pub fn sc_store_render_with(store: *mut sc_store, coeffs: *const c_double,
                                opts: *const sc_store_render_opts, img: *mut sc_image)
                                -> sc_status;
    pub fn sc_store_footprint(store: *mut sc_store, i: i32, j: i32, k: i32,
                              out: *mut sc_store_entry, cap: usize, count: *mut usize)
                              -> sc_status;
    pub fn sc_store_map_axis(store: *const sc_store, axis: *const c_char,
                             map: *mut sc_view_map) -> sc_status;
    pub fn sc_view_map_parse(ctx: *mut sc_context, text: *const c_char,
                             map: *mut sc_view_map) -> sc_status;

    pub fn sc_session_opts_init_sized(opts: *mut sc_session_opts, size: usize);
    pub fn sc_session_create(ctx: *mut sc_context, store: *mut sc_store, coeffs: *const c_double,
                             opts: *const sc_session_opts, out: *mut *mut sc_session)
                             -> sc_status;
    pub fn sc_session_create_storeless(ctx: *mut sc_context, vol: *const sc_volume,
                                       cam: *const sc_camera, opts: *const sc_session_opts,
                                       out: *mut *mut sc_session) -> sc_status;
    pub fn sc_session_destroy(s: *mut sc_session);
    pub fn sc_session_edit(s: *mut sc_session, edits: *const sc_edit, n: usize,
                           dirty: *mut sc_rect) -> sc_status;
    pub fn sc_session_brush(s: *mut sc_session, brush: *const sc_brush, dirty: *mut sc_rect)
                            -> sc_status;
    pub fn sc_session_set_progress(s: *mut sc_session, progress: sc_progress_fn,
                                   user: *mut c_void);
    pub fn sc_session_take_dirty(s: *mut sc_session, view: c_int, out: *mut sc_rect);
    pub fn sc_session_view_display(s: *const sc_session, view: c_int, rect: *const sc_rect,
                                   display: *const sc_display, t: *mut f32, y: *mut f32,
                                   rgb: *mut f32) -> sc_status;
    pub fn sc_session_view_image(s: *const sc_session, view: c_int, img: *mut sc_image)
                                 -> sc_status;
    pub fn sc_session_view_size(s: *const sc_session, view: c_int, w: *mut i32, h: *mut i32);
    pub fn sc_session_view_count(s: *const sc_session) -> c_int;
    pub fn sc_session_add_view(s: *mut sc_session, store: *mut sc_store,
                               map: *const sc_view_map, index: *mut c_int) -> sc_status;
    pub fn sc_session_coeffs(s: *const sc_session) -> *const c_double;
    pub fn sc_session_get_stats(s: *const sc_session, st: *mut sc_session_stats);
    pub fn sc_session_view_table(s: *const sc_session, view: c_int, info: *mut sc_table_info)
        -> sc_status;
    pub fn sc_color_opts_init_sized(opts: *mut sc_color_opts, size: usize);
    pub fn sc_render_color(vol: *const sc_volume, cam: *const sc_camera, opts: *const sc_color_opts,
                           rgba: *mut c_double, err: *mut c_double) -> sc_status;
    pub fn sc_colormap(name: *const c_char, lo: c_double, hi: c_double, q: *mut c_double,
                       rgb: *mut c_double, cap: i32) -> i32;
    pub fn sc_session_set_color(s: *mut sc_session, opts: *const sc_color_opts) -> sc_status;
    pub fn sc_session_view_color(s: *const sc_session, view: c_int, rect: *const sc_rect,
                                 rgba: *mut c_double, err: *mut c_double) -> sc_status;
    pub fn sc_image_display_planes(img: *const sc_image, display: *const sc_display,
                                   rect: *const sc_rect, y: *mut c_double, s_: *mut c_double)
                                   -> sc_status;
    pub fn sc_session_view_display_planes(s: *const sc_session, view: c_int,
                                          rect: *const sc_rect, display: *const sc_display,
                                          y: *mut c_double, s_: *mut c_double) -> sc_status;
    pub fn sc_session_set_history(s: *mut sc_session, max_bytes: usize) -> sc_status;
    pub fn sc_session_step_begin(s: *mut sc_session);
    pub fn sc_session_step_end(s: *mut sc_session);
    pub fn sc_session_undo(s: *mut sc_session, dirty: *mut sc_rect) -> sc_status;
    pub fn sc_session_redo(s: *mut sc_session, dirty: *mut sc_rect) -> sc_status;
    pub fn sc_session_get_history(s: *const sc_session, info: *mut sc_history_info);
}

// ---- scenes (splinecast_scene.h), with the `scenes` feature ----------

#[cfg(feature = "scenes")]
mod scenes {
    use super::*;

    #[repr(C)]
    pub struct sc_scene {
        _p: [u8; 0],
    }
    #[repr(C)]
    pub struct sc_scene_store {
        _p: [u8; 0],
    }
    #[repr(C)]
    pub struct sc_scene_session {
        _p: [u8; 0],
    }

    pub const SC_RAY_SETUP_AUTO: c_int = 0;
    pub const SC_RAY_SETUP_PLAIN: c_int = 1;
    pub const SC_RAY_SETUP_EMBREE: c_int = 2;

    #[repr(C)]
    #[derive(Clone, Copy, Debug)]
    pub struct sc_scene_edit {
        pub op: c_int,
        pub patch: c_int,
        pub i: i32,
        pub j: i32,
        pub k: i32,
        pub value: c_double,
    }

    extern "C" {
        pub fn sc_scene_create(ctx: *mut sc_context, out: *mut *mut sc_scene) -> sc_status;
        pub fn sc_scene_destroy(scene: *mut sc_scene);
        pub fn sc_scene_add_patch(scene: *mut sc_scene, desc: *const sc_volume_desc,
                                  index: *mut c_int) -> sc_status;
        pub fn sc_scene_patch_count(scene: *const sc_scene) -> c_int;
        pub fn sc_scene_patch(scene: *const sc_scene, index: c_int) -> *const sc_volume;
        pub fn sc_scene_load(ctx: *mut sc_context, path: *const c_char, out: *mut *mut sc_scene)
            -> sc_status;
        pub fn sc_scene_camera(scene: *const sc_scene, desc: *const sc_camera_desc,
                               out: *mut *mut sc_camera) -> sc_status;
        pub fn sc_scene_render(scene: *const sc_scene, cam: *const sc_camera,
                               opts: *const sc_render_opts, setup: c_int, img: *mut sc_image)
            -> sc_status;
        pub fn sc_scene_render_color(scene: *const sc_scene, cam: *const sc_camera,
                                     opts: *const sc_color_opts, setup: c_int, rgba: *mut f64,
                                     err: *mut f64) -> sc_status;
        pub fn sc_scene_have_embree() -> c_int;
        pub fn sc_scene_preprocess(scene: *const sc_scene, cam: *const sc_camera,
                                   path: *const c_char, opts: *const sc_preprocess_opts)
            -> sc_status;
        pub fn sc_scene_store_open(ctx: *mut sc_context, path: *const c_char,
                                   opts: *const sc_store_open_opts, out: *mut *mut sc_scene_store)
            -> sc_status;
        pub fn sc_scene_store_close(store: *mut sc_scene_store);
        pub fn sc_scene_store_patch_count(store: *const sc_scene_store) -> c_int;
        pub fn sc_scene_store_first_coefficient(store: *const sc_scene_store, patch: c_int) -> u64;
        pub fn sc_scene_store_patch(store: *const sc_scene_store, patch: c_int) -> *mut sc_store;
        pub fn sc_scene_store_render(store: *mut sc_scene_store, scene: *const sc_scene,
                                     threads: c_int, img: *mut sc_image) -> sc_status;
        pub fn sc_scene_store_render_with(store: *mut sc_scene_store, scene: *const sc_scene,
                                          opts: *const sc_store_render_opts, img: *mut sc_image)
                                          -> sc_status;
        pub fn sc_scene_session_create(ctx: *mut sc_context, store: *mut sc_scene_store,
                                       scene: *const sc_scene, opts: *const sc_session_opts,
                                       out: *mut *mut sc_scene_session) -> sc_status;
        pub fn sc_scene_session_create_storeless(ctx: *mut sc_context, scene: *const sc_scene,
                                                 cam: *const sc_camera,
                                                 opts: *const sc_session_opts,
                                                 out: *mut *mut sc_scene_session) -> sc_status;
        pub fn sc_scene_session_destroy(s: *mut sc_scene_session);
        pub fn sc_scene_session_edit(s: *mut sc_scene_session, edits: *const sc_scene_edit,
                                     n: usize, dirty: *mut sc_rect) -> sc_status;
        pub fn sc_scene_session_set_progress(s: *mut sc_scene_session, progress: sc_progress_fn,
                                             user: *mut c_void);
        pub fn sc_scene_session_brush(s: *mut sc_scene_session, brush: *const sc_brush,
                                      dirty: *mut sc_rect) -> sc_status;
        pub fn sc_scene_session_image(s: *const sc_scene_session, img: *mut sc_image)
            -> sc_status;
        pub fn sc_scene_session_size(s: *const sc_scene_session, w: *mut i32, h: *mut i32);
        pub fn sc_scene_session_coeffs(s: *const sc_scene_session, patch: c_int,
                                       count: *mut usize) -> *const c_double;
        pub fn sc_scene_session_get_stats(s: *const sc_scene_session, st: *mut sc_session_stats);
        pub fn sc_scene_session_set_color(s: *mut sc_scene_session, opts: *const sc_color_opts)
            -> sc_status;
        pub fn sc_scene_set_patch_color(scene: *mut sc_scene, index: c_int,
                                        rgb: *const *const c_double) -> sc_status;
        pub fn sc_scene_patch_has_color(scene: *const sc_scene, index: c_int) -> c_int;
        pub fn sc_scene_session_color(s: *const sc_scene_session, rect: *const sc_rect,
                                      rgba: *mut c_double, err: *mut c_double) -> sc_status;
    }
}
#[cfg(feature = "scenes")]
pub use scenes::*;

/// Defaults for `opts`, sized as this crate declares the struct (the C
/// header's `sc_render_opts_init` is inline, so it is not a symbol).
///
/// # Safety
/// `opts` must point to writable memory for one `sc_render_opts`.
pub unsafe fn sc_render_opts_init(opts: *mut sc_render_opts) {
    sc_render_opts_init_sized(opts, std::mem::size_of::<sc_render_opts>())
}

/// Defaults for `opts`, sized as this crate declares the struct (the C
/// header's `sc_color_opts_init` is inline, so it is not a symbol).
///
/// # Safety
/// `opts` must point to writable memory for one `sc_color_opts`.
pub unsafe fn sc_color_opts_init(opts: *mut sc_color_opts) {
    sc_color_opts_init_sized(opts, std::mem::size_of::<sc_color_opts>())
}

/// Defaults for `opts`, sized as this crate declares the struct (the C
/// header's `sc_preprocess_opts_init` is inline, so it is not a symbol).
///
/// # Safety
/// `opts` must point to writable memory for one `sc_preprocess_opts`.
pub unsafe fn sc_preprocess_opts_init(opts: *mut sc_preprocess_opts) {
    sc_preprocess_opts_init_sized(opts, std::mem::size_of::<sc_preprocess_opts>())
}

/// Defaults for `opts`, sized as this crate declares the struct (the C
/// header's `sc_store_open_opts_init` is inline, so it is not a symbol).
///
/// # Safety
/// `opts` must point to writable memory for one `sc_store_open_opts`.
pub unsafe fn sc_store_open_opts_init(opts: *mut sc_store_open_opts) {
    sc_store_open_opts_init_sized(opts, std::mem::size_of::<sc_store_open_opts>())
}

/// `sc_store_merge_opts_init` (inline in the header).
/// # Safety
/// `opts` must point to writable memory for one `sc_store_merge_opts`.
pub unsafe fn sc_store_merge_opts_init(opts: *mut sc_store_merge_opts) {
    sc_store_merge_opts_init_sized(opts, std::mem::size_of::<sc_store_merge_opts>())
}

/// Defaults for `opts`, sized as this crate declares the struct (the C
/// header's `sc_session_opts_init` is inline, so it is not a symbol).
///
/// # Safety
/// `opts` must point to writable memory for one `sc_session_opts`.
pub unsafe fn sc_session_opts_init(opts: *mut sc_session_opts) {
    sc_session_opts_init_sized(opts, std::mem::size_of::<sc_session_opts>())
}

/// Defaults for `opts`, sized as this crate declares the struct (the C
/// header's `sc_store_render_opts_init` is inline, so it is not a symbol).
///
/// # Safety
/// `opts` must point to writable memory for one `sc_store_render_opts`.
pub unsafe fn sc_store_render_opts_init(opts: *mut sc_store_render_opts) {
    sc_store_render_opts_init_sized(opts, std::mem::size_of::<sc_store_render_opts>())
}
