//! Safe Rust API for splinecast: exact direct rendering and interactive
//! editing of trivariate B-spline volumes.
//!
//! Every handle owns its C object and its own error context and frees them
//! on drop. Borrowing follows the C contracts: a [`Volume`] borrows its
//! coefficient slice; a [`Session`] borrows the [`Store`]s it reads; image
//! planes are slices of the library's memory. Errors carry the library's
//! message. `Send`/`Sync` are implemented only where the C side documents
//! thread safety: renders of one volume may run concurrently, store reads
//! are thread-safe, a session is used by one thread at a time.
//!
//! ```no_run
//! use splinecast::*;
//! let p = vec![50.0; 20 * 20 * 20];
//! let vol = Volume::new(&p, [20, 20, 20], 4).unwrap();
//! let cam = Camera::axis(&vol, "+z", 64, 64).unwrap();
//! let img = render(&vol, &cam, None).unwrap();
//! println!("{}", img.tau()[32 * 64 + 32]);
//! ```
//!
//! A session is `Send` (it may move to another thread) but not `Sync`
//! (two threads cannot share one), so this does not compile (E0277: not
//! `Sync`):
//!
//! ```compile_fail,E0277
//! fn shared<T: Sync>() {}
//! shared::<splinecast::Session<'static>>();
//! ```
//!
//! and neither does handing a session to two threads at once (E0499):
//!
//! ```compile_fail,E0499
//! use splinecast::*;
//! let p = vec![50.0; 8 * 8 * 8];
//! let vol = Volume::new(&p, [8, 8, 8], 4).unwrap();
//! let cam = Camera::axis(&vol, "+z", 8, 8).unwrap();
//! let mut s = Session::storeless(&vol, &cam, None).unwrap();
//! std::thread::scope(|t| {
//!     t.spawn(|| s.add1(4, 4, 4, 1.0));
//!     t.spawn(|| s.add1(4, 4, 4, 1.0));
//! });
//! ```
use splinecast_sys as ffi;
use std::ffi::{CStr, CString};
use std::marker::PhantomData;
use std::os::raw::{c_char, c_int};
use std::path::Path;
use std::ptr;
use std::sync::Arc;

mod progress;
#[cfg(feature = "scenes")]
mod scene;
mod surface;
pub use progress::{Progress, CANCELLED};
use progress::{watched, Held};
#[cfg(feature = "scenes")]
pub use scene::*;
pub use surface::*;
/// A pixel rectangle [x0, x1) x [y0, y1) (empty when x0 >= x1).
pub use splinecast_sys::sc_rect as Rect;
/// Undo and redo counts of a session ([`Session::history`]).
pub use splinecast_sys::sc_history_info as HistoryInfo;
/// A footprint table's description, and its kinds (`kind`).
pub use splinecast_sys::{sc_table_info as TableInfo, SC_TABLE_AXIS as TABLE_AXIS,
                         SC_TABLE_GRID as TABLE_GRID};

/// A library error: its status code and message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    pub status: i32,
    pub message: String,
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}
impl std::error::Error for Error {}

pub type Result<T> = std::result::Result<T, Error>;

/// An owned sc_context: the allocator and the error record.
struct Ctx(*mut ffi::sc_context);

impl Ctx {
    fn new() -> Result<Ctx> {
        let c = unsafe { ffi::sc_context_create(ptr::null()) };
        if c.is_null() {
            return Err(Error { status: 2, message: "out of memory".into() });
        }
        Ok(Ctx(c))
    }
    /// The pending error of this context (or the status string).
    fn err(&self, st: ffi::sc_status) -> Error {
        let mut msg: *const std::os::raw::c_char = ptr::null();
        let code = unsafe { ffi::sc_context_error(self.0, &mut msg) };
        let text = if msg.is_null() {
            unsafe { CStr::from_ptr(ffi::sc_status_string(st)) }.to_string_lossy().into_owned()
        } else {
            unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned()
        };
        Error { status: if code != 0 { code } else { st }, message: text }
    }
    fn check(&self, st: ffi::sc_status) -> Result<()> {
        if st == ffi::SC_OK {
            Ok(())
        } else {
            Err(self.err(st))
        }
    }
}

impl Drop for Ctx {
    fn drop(&mut self) {
        unsafe { ffi::sc_context_destroy(self.0) }
    }
}
// The error record is guarded by a mutex in C.
unsafe impl Send for Ctx {}
unsafe impl Sync for Ctx {}

fn cpath(p: &Path) -> Result<CString> {
    CString::new(p.to_string_lossy().as_bytes())
        .map_err(|_| Error { status: 1, message: format!("path {:?} contains NUL", p) })
}

/// A volume borrowing its coefficients (C order, `dims[0]*dims[1]*dims[2]`).
pub struct Volume<'a> {
    raw: *mut ffi::sc_volume,
    ctx: Ctx,
    coeffs: &'a [f64],
    dims: [i32; 3],
}

impl<'a> Volume<'a> {
    /// Equal orders on all axes, valid domain, identity placement.
    pub fn new(coeffs: &'a [f64], dims: [i32; 3], order: i32) -> Result<Volume<'a>> {
        Volume::with(coeffs, dims, [order; 3], false, None)
    }

    /// Every option: orders per axis, the full domain, an affine placement
    /// (row-major `[A | b]`).
    pub fn with(coeffs: &'a [f64], dims: [i32; 3], order: [i32; 3], full_domain: bool,
                placement: Option<[f64; 12]>) -> Result<Volume<'a>> {
        let ctx = Ctx::new()?;
        let n: i64 = dims.iter().map(|&d| d as i64).product();
        if dims.iter().any(|&d| d < 1) || n as usize != coeffs.len() {
            return Err(Error { status: 1, message: format!(
                "{} coefficients for dims {:?}", coeffs.len(), dims) });
        }
        let mut d = unsafe {
            let mut d = std::mem::zeroed::<ffi::sc_volume_desc>();
            ffi::sc_volume_desc_init(&mut d);
            d
        };
        d.dims = dims;
        d.order = order;
        d.domain = full_domain as c_int;
        if let Some(p) = placement {
            d.placement = p;
        }
        d.coeffs = coeffs.as_ptr();
        d.copy_coeffs = 0;
        let mut raw = ptr::null_mut();
        ctx.check(unsafe { ffi::sc_volume_create(ctx.0, &d, &mut raw) })?;
        Ok(Volume { raw, ctx, coeffs, dims })
    }

    pub fn coeffs(&self) -> &'a [f64] {
        self.coeffs
    }
    /// The C description (orders, domain, placement; coeffs points here).
    #[allow(dead_code)] // used by the scenes feature
    fn desc(&self) -> ffi::sc_volume_desc {
        let mut d = unsafe { std::mem::zeroed::<ffi::sc_volume_desc>() };
        unsafe { ffi::sc_volume_get_desc(self.raw, &mut d) };
        d
    }
    pub fn dims(&self) -> [i32; 3] {
        self.dims
    }
}

impl Drop for Volume<'_> {
    fn drop(&mut self) {
        unsafe { ffi::sc_volume_destroy(self.raw) }
    }
}
// sc_render on a const volume may run from several threads.
unsafe impl Send for Volume<'_> {}
unsafe impl Sync for Volume<'_> {}

/// A camera (docs/math.md, Cameras).
pub struct Camera {
    raw: *mut ffi::sc_camera,
    _ctx: Arc<Ctx>, /* its own, or the scene's it was made in */
}

/// How to build a camera: fill what you need, the rest takes the documented defaults (docs/math.md, Cameras).
#[derive(Clone, Debug, Default)]
pub struct CameraSpec {
    pub width: i32,
    pub height: i32,
    pub axis: Option<String>,
    pub dir: Option<[f64; 3]>,
    pub up: Option<[f64; 3]>,
    pub center: Option<[f64; 3]>,
    pub pixel_size: Option<f64>,
    pub eye: Option<[f64; 3]>,
    pub target: Option<[f64; 3]>,
    pub fovy_deg: Option<f64>,
}

impl CameraSpec {
    /// The C description (the documented defaults for what is not set).
    fn desc(&self) -> Result<ffi::sc_camera_desc> {
        let mut d = unsafe { std::mem::zeroed::<ffi::sc_camera_desc>() };
        unsafe { ffi::sc_camera_desc_init(&mut d, self.width, self.height) };
        if let Some(a) = &self.axis {
            let c = CString::new(a.as_str()).unwrap_or_default();
            if unsafe { ffi::sc_camera_desc_axis(&mut d, c.as_ptr()) } != 0 {
                return Err(Error { status: 1, message: format!("axis {:?}: expected +x .. -z", a) });
            }
        }
        if let Some(v) = self.dir {
            d.dir = v;
        }
        if let Some(v) = self.up {
            d.up = v;
            d.flags |= ffi::SC_CAMERA_HAS_UP;
        }
        if let Some(v) = self.center {
            d.center = v;
            d.flags |= ffi::SC_CAMERA_HAS_CENTER;
        }
        if let Some(v) = self.pixel_size {
            d.pixel_size = v;
            d.flags |= ffi::SC_CAMERA_HAS_PIXEL_SIZE;
        }
        if let Some(v) = self.eye {
            d.eye = v;
            d.projection = ffi::SC_PERSPECTIVE;
        }
        if let Some(v) = self.target {
            d.target = v;
            d.flags |= ffi::SC_CAMERA_HAS_TARGET;
        }
        if let Some(v) = self.fovy_deg {
            d.fovy_deg = v;
        }
        Ok(d)
    }
}

impl Camera {
    pub fn new(framing: &Volume, spec: &CameraSpec) -> Result<Camera> {
        let ctx = Ctx::new()?;
        let d = spec.desc()?;
        let mut raw = ptr::null_mut();
        ctx.check(unsafe { ffi::sc_camera_create(ctx.0, &d, framing.raw, &mut raw) })?;
        Ok(Camera { raw, _ctx: Arc::new(ctx) })
    }

    /// An axis view ("+x" .. "-z") with default framing.
    pub fn axis(framing: &Volume, axis: &str, width: i32, height: i32) -> Result<Camera> {
        Camera::new(framing, &CameraSpec { width, height, axis: Some(axis.into()),
                                           ..Default::default() })
    }

    pub fn info(&self) -> ffi::sc_camera_info {
        let mut i = unsafe { std::mem::zeroed() };
        unsafe { ffi::sc_camera_get_info(self.raw, &mut i) };
        i
    }
}

impl Drop for Camera {
    fn drop(&mut self) {
        unsafe { ffi::sc_camera_destroy(self.raw) }
    }
}
unsafe impl Send for Camera {}
unsafe impl Sync for Camera {}

/// An image: planes as slices of the library's memory.
pub struct Image {
    raw: *mut ffi::sc_image,
    ctx: Ctx,
    w: i32,
    h: i32,
}

impl Image {
    pub fn new(width: i32, height: i32) -> Result<Image> {
        let ctx = Ctx::new()?;
        let mut raw = ptr::null_mut();
        ctx.check(unsafe { ffi::sc_image_create(ctx.0, width, height, &mut raw) })?;
        Ok(Image { raw, ctx, w: width, h: height })
    }
    pub fn size(&self) -> (i32, i32) {
        (self.w, self.h)
    }
    fn plane(&self, p: *mut f64, depth: usize) -> &[f64] {
        unsafe { std::slice::from_raw_parts(p, self.w as usize * self.h as usize * depth) }
    }
    /// Optical depth, row-major, row 0 at the top.
    pub fn tau(&self) -> &[f64] {
        self.plane(unsafe { ffi::sc_image_tau(self.raw) }, 1)
    }
    pub fn alpha(&self) -> &[f64] {
        self.plane(unsafe { ffi::sc_image_alpha(self.raw) }, 1)
    }
    pub fn z(&self) -> &[f64] {
        self.plane(unsafe { ffi::sc_image_z(self.raw) }, 1)
    }
    /// Three values a pixel.
    pub fn normal(&self) -> &[f64] {
        self.plane(unsafe { ffi::sc_image_normal(self.raw) }, 3)
    }
    pub fn shade(&self) -> &[f64] {
        self.plane(unsafe { ffi::sc_image_shade(self.raw) }, 1)
    }
    /// The exact maximum (or minimum) of q along each ray, 0 off D.
    pub fn extremum(&self) -> &[f64] {
        self.plane(unsafe { ffi::sc_image_extremum(self.raw) }, 1)
    }
    /// Where the extremum is reached (+inf off D).
    pub fn extremum_s(&self) -> &[f64] {
        self.plane(unsafe { ffi::sc_image_extremum_s(self.raw) }, 1)
    }
    /// What the extremum planes hold.
    pub fn has_extremum(&self) -> Extremum {
        match unsafe { ffi::sc_image_has_extremum(self.raw) } {
            1 => Extremum::Max,
            -1 => Extremum::Min,
            _ => Extremum::None,
        }
    }
    /// (T, Y, RGB) display values, Y and RGB in [0, 1].
    pub fn display(&self, d: &Display) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        let n = self.w as usize * self.h as usize;
        let (mut t, mut y, mut rgb) = (vec![0f32; n], vec![0f32; n], vec![0f32; 3 * n]);
        let raw = d.raw();
        unsafe {
            ffi::sc_image_display(self.raw, &raw, t.as_mut_ptr(), y.as_mut_ptr(), rgb.as_mut_ptr())
        };
        (t, y, rgb)
    }
    /// What [`Image::display`] blends, in doubles, over `rect`: the gray
    /// value Y and the shade S (NaN where no surface was hit); the rule is
    /// [`Session::display_planes`]'.
    pub fn display_planes(&self, rect: Rect, d: &Display) -> Result<(Vec<f64>, Vec<f64>)> {
        let w = (rect.x1 - rect.x0).max(0) as usize;
        let h = (rect.y1 - rect.y0).max(0) as usize;
        let (mut y, mut s) = (vec![0f64; w * h], vec![0f64; w * h]);
        let raw = d.raw();
        self.ctx.check(unsafe {
            ffi::sc_image_display_planes(self.raw, &raw, &rect, y.as_mut_ptr(), s.as_mut_ptr())
        })?;
        Ok((y, s))
    }
    /// OpenEXR with the channels the README lists, as the CLI writes.
    pub fn write_exr(&self, path: &Path, sigma: f64, blend: f64) -> Result<()> {
        self.write_exr_with(path, &Display { sigma, blend, ..Display::default() })
    }
    /// The same with every display setting.
    pub fn write_exr_with(&self, path: &Path, d: &Display) -> Result<()> {
        let p = cpath(path)?;
        let raw = d.raw();
        self.ctx.check(unsafe { ffi::sc_image_write_exr(self.ctx.0, self.raw, p.as_ptr(), &raw) })
    }
}

/// The running C library's version, "major.minor.patch".
pub fn version() -> &'static str {
    unsafe { CStr::from_ptr(ffi::sc_version_string()) }.to_str().unwrap_or("?")
}

/// The instruction set the kernels run with: "generic", "avx2", "avx512"
/// (chosen from the CPU at first use; the environment variable
/// SPLINECAST_CPU forces one) or "native".  Err when SPLINECAST_CPU names
/// a set that is unknown or that this CPU lacks (the generic kernels then
/// run).
pub fn cpu_path() -> Result<&'static str> {
    let mut why: *const c_char = ptr::null();
    let st = unsafe { ffi::sc_cpu_status(&mut why) };
    let path = unsafe { CStr::from_ptr(ffi::sc_cpu_path()) }.to_str().unwrap_or("?");
    if st != 0 {
        let msg = unsafe { CStr::from_ptr(why) }.to_string_lossy().into_owned();
        return Err(Error { status: st, message: msg });
    }
    Ok(path)
}

/// Otsu's threshold of values (256 bins over their range).
pub fn otsu(values: &[f64]) -> Result<f64> {
    let ctx = Ctx::new()?;
    let mut t = 0.0;
    ctx.check(unsafe { ffi::sc_otsu_threshold(ctx.0, values.as_ptr(), values.len(), &mut t) })?;
    Ok(t)
}

impl Drop for Image {
    fn drop(&mut self) {
        unsafe { ffi::sc_image_destroy(self.raw) }
    }
}
unsafe impl Send for Image {}
unsafe impl Sync for Image {}

/// A transfer function (docs/math.md, Colour): colours at increasing
/// values of q, linear between them, constant past the ends; `opacity`
/// scales sigma.
#[derive(Clone, Debug, PartialEq)]
pub struct Transfer {
    pub q: Vec<f64>,
    pub rgb: Vec<[f64; 3]>,
    pub opacity: f64,
}

impl Transfer {
    /// A built-in map ("viridis", "ct", "gray") spread over [lo, hi].
    pub fn builtin(name: &str, lo: f64, hi: f64) -> Option<Transfer> {
        let c = CString::new(name).ok()?;
        let (mut q, mut rgb) = (vec![0f64; 64], vec![0f64; 192]);
        let n = unsafe { ffi::sc_colormap(c.as_ptr(), lo, hi, q.as_mut_ptr(), rgb.as_mut_ptr(), 64) };
        if n <= 0 {
            return None;
        }
        q.truncate(n as usize);
        let rgb = (0..n as usize).map(|k| [rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]]).collect();
        Some(Transfer { q, rgb, opacity: 1.0 })
    }
}

/// How a coloured render integrates: absorption scale, the emission's
/// relative tolerance, the background, threads (0: one per CPU).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorOptions {
    pub sigma: f64,
    pub tol: f64,
    pub background: [f64; 3],
    pub threads: i32,
}

impl Default for ColorOptions {
    fn default() -> ColorOptions {
        ColorOptions { sigma: 1.0, tol: 1e-6, background: [0.0; 3], threads: 0 }
    }
}

/// The C options of `o`, no emission set yet.
pub(crate) fn color_opts(o: &ColorOptions) -> ffi::sc_color_opts {
    let mut co = unsafe {
        let mut co = std::mem::MaybeUninit::<ffi::sc_color_opts>::zeroed();
        ffi::sc_color_opts_init(co.as_mut_ptr());
        co.assume_init()
    };
    co.sigma = o.sigma;
    co.tol = o.tol;
    co.background = o.background;
    co.threads = o.threads;
    co
}

/// The C options for `tf` (whose arrays must outlive their use).
fn color_raw(tf: &Transfer, flat: &[f64], o: &ColorOptions, raw_tf: &mut ffi::sc_transfer)
             -> ffi::sc_color_opts {
    let mut co = color_opts(o);
    *raw_tf = ffi::sc_transfer { n: tf.q.len() as i32, q: tf.q.as_ptr(), rgb: flat.as_ptr(),
                                 opacity: tf.opacity };
    co.transfer = raw_tf;
    co
}

/// A coloured render of `cam`'s pixels with `tf` through `call` (the C
/// options, the rgba and error buffers): (rgba, error estimate).
pub(crate) fn color_images(cam: &Camera, tf: &Transfer, o: &ColorOptions,
                           call: impl FnOnce(&ffi::sc_color_opts, *mut f64, *mut f64) -> Result<()>)
                           -> Result<(Vec<f64>, Vec<f64>)> {
    let info = cam.info();
    let n = info.width as usize * info.height as usize;
    let (mut rgba, mut err) = (vec![0f64; 4 * n], vec![0f64; n]);
    let flat: Vec<f64> = tf.rgb.iter().flatten().copied().collect();
    let mut raw_tf = ffi::sc_transfer { n: 0, q: ptr::null(), rgb: ptr::null(), opacity: 1.0 };
    let co = color_raw(tf, &flat, o, &mut raw_tf);
    call(&co, rgba.as_mut_ptr(), err.as_mut_ptr())?;
    Ok((rgba, err))
}

/// Emission-absorption render: RGBA (4 a pixel: I and 1 - exp(-sigma
/// tau(L))) and each pixel's error estimate, row-major.
pub fn render_color(vol: &Volume, cam: &Camera, tf: &Transfer, o: &ColorOptions)
                    -> Result<(Vec<f64>, Vec<f64>)> {
    color_images(cam, tf, o, |co, rgba, err| {
        vol.ctx.check(unsafe { ffi::sc_render_color(vol.raw, cam.raw, co, rgba, err) })
    })
}

/// Emission-absorption render with a colour volume: `rgb` holds the R, G
/// and B channels as volumes on `vol`'s mesh (dims, orders, domain and
/// placement equal); the emitted colour is their value along the ray.
/// Returns (rgba, error estimate) as [`render_color`].
pub fn render_color_volume(vol: &Volume, cam: &Camera, rgb: [&Volume; 3], o: &ColorOptions)
                           -> Result<(Vec<f64>, Vec<f64>)> {
    let info = cam.info();
    let n = info.width as usize * info.height as usize;
    let (mut rgba, mut err) = (vec![0f64; 4 * n], vec![0f64; n]);
    let mut co = color_opts(o);
    co.color = [rgb[0].raw as *const _, rgb[1].raw as *const _, rgb[2].raw as *const _];
    vol.ctx.check(unsafe {
        ffi::sc_render_color(vol.raw, cam.raw, &co, rgba.as_mut_ptr(), err.as_mut_ptr())
    })?;
    Ok((rgba, err))
}

/// Direct exact render; `iso` turns the shaded iso-surface on (default
/// lighting).
pub fn render(vol: &Volume, cam: &Camera, iso: Option<f64>) -> Result<Image> {
    render_with(vol, cam, &RenderOptions { surface: iso.map(Surface::at), ..Default::default() })
}

/// Direct exact render with every option: the surface and its lighting,
/// an exact MIP or MinIP.
pub fn render_with(vol: &Volume, cam: &Camera, opts: &RenderOptions) -> Result<Image> {
    render_opts_progress(vol, cam, opts, None)
}

/// [`render_with`], reporting to `progress` (false cancels: [`CANCELLED`]).
pub fn render_with_progress(vol: &Volume, cam: &Camera, opts: &RenderOptions,
                            progress: Progress) -> Result<Image> {
    render_opts_progress(vol, cam, opts, Some(progress))
}

fn render_opts_progress(vol: &Volume, cam: &Camera, opts: &RenderOptions,
                        progress: Option<Progress>) -> Result<Image> {
    let info = cam.info();
    let img = Image::new(info.width, info.height)?;
    let mut o = opts.raw();
    watched(progress, |f, user| {
        o.progress = f;
        o.progress_user = user;
        vol.ctx.check(unsafe { ffi::sc_render(vol.raw, cam.raw, &o, img.raw) })
    })?;
    Ok(img)
}

/// How a store keeps footprints (docs/store-format.md): `Auto` is a table
/// for orthographic views and pages otherwise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Footprints {
    Auto,
    Pages,
    Table,
}

/// Preprocessing options (see splinecast_store.h).  `table_nodes`: nodes a
/// pixel of a table store's footprint table (0: the default).
#[derive(Clone, Debug)]
pub struct PreprocessOptions {
    pub bits: i32,
    pub paper_bound: bool,
    pub seed: u64,
    pub threads: i32,
    pub brick: i32,
    pub editable: Option<([i32; 3], [i32; 3])>,
    pub footprints: Footprints,
    pub table_nodes: i32,
    /// Some((k, n)): write part k (1..=n) of n instead of the store, a
    /// balanced range of its pages ([`merge`] joins the parts; page
    /// stores only)
    pub shard: Option<(i32, i32)>,
}

impl Default for PreprocessOptions {
    fn default() -> Self {
        PreprocessOptions { bits: 8, paper_bound: false, seed: 1, threads: 0, brick: 8, editable: None,
                            footprints: Footprints::Auto, table_nodes: 0, shard: None }
    }
}

/// Join preprocess's parts into the store at `out` (byte for byte the store
/// preprocess writes without shards), or with `manifest` write a manifest
/// of them, which [`Store::open`] opens as that store.
pub fn merge(parts: &[&Path], out: &Path, manifest: bool) -> Result<()> {
    let ctx = Ctx::new()?;
    let owned: Vec<CString> = parts.iter().map(|p| cpath(p)).collect::<Result<_>>()?;
    let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
    let o = cpath(out)?;
    let mut mo = ffi::sc_store_merge_opts { size: 0, manifest: 0, io: ptr::null() };
    unsafe { ffi::sc_store_merge_opts_init(&mut mo) };
    mo.manifest = manifest as c_int;
    ctx.check(unsafe { ffi::sc_store_merge(ctx.0, ptrs.as_ptr(), ptrs.len() as c_int, o.as_ptr(), &mo) })
}

/// A footprint table (splinecast_store.h, `sc_table_info`): None for a page
/// store or a view without one.
fn table_info(raw: ffi::sc_table_info) -> Option<ffi::sc_table_info> {
    if raw.kind == ffi::SC_TABLE_NONE { None } else { Some(raw) }
}

/// Build the weight store of (vol, cam) at path.
impl PreprocessOptions {
    fn raw(&self) -> ffi::sc_preprocess_opts {
        let mut o = unsafe { std::mem::zeroed::<ffi::sc_preprocess_opts>() };
        unsafe { ffi::sc_preprocess_opts_init(&mut o) };
        o.bits = self.bits;
        o.bound = self.paper_bound as c_int;
        o.seed = self.seed;
        o.threads = self.threads;
        o.brick = self.brick;
        o.footprints = match self.footprints {
            Footprints::Auto => ffi::SC_FOOTPRINTS_AUTO,
            Footprints::Pages => ffi::SC_FOOTPRINTS_PAGES,
            Footprints::Table => ffi::SC_FOOTPRINTS_TABLE,
        };
        o.table_nodes = self.table_nodes;
        if let Some((k, n)) = self.shard {
            o.shard_index = k;
            o.shard_count = n;
        }
        if let Some((lo, hi)) = self.editable {
            o.has_editable = 1;
            o.editable_lo = lo;
            o.editable_hi = hi;
        }
        o
    }
}

pub fn preprocess(vol: &Volume, cam: &Camera, path: &Path, opts: &PreprocessOptions) -> Result<()> {
    preprocess_opts_progress(vol, cam, path, opts, None)
}

/// [`preprocess`], reporting to `progress`; a cancelled run leaves no file
/// (one already at `path` stays as it was).
pub fn preprocess_with_progress(vol: &Volume, cam: &Camera, path: &Path,
                                opts: &PreprocessOptions, progress: Progress) -> Result<()> {
    preprocess_opts_progress(vol, cam, path, opts, Some(progress))
}

fn preprocess_opts_progress(vol: &Volume, cam: &Camera, path: &Path, opts: &PreprocessOptions,
                            progress: Option<Progress>) -> Result<()> {
    let p = cpath(path)?;
    let mut o = opts.raw();
    watched(progress, |f, user| {
        o.progress = f;
        o.progress_user = user;
        vol.ctx.check(unsafe { ffi::sc_preprocess(vol.raw, cam.raw, p.as_ptr(), &o) })
    })
}

/// Store open options: a page cache of mem_budget bytes (0: the default,
/// the smaller of the store's size and a quarter of RAM).
fn open_opts(mem_budget: usize) -> ffi::sc_store_open_opts {
    let mut o = ffi::sc_store_open_opts { size: 0, mem_budget: 0, io: ptr::null() };
    unsafe { ffi::sc_store_open_opts_init(&mut o) };
    if mem_budget > 0 {
        o.mem_budget = mem_budget;
    }
    o
}

/// An open store, read under a RAM budget.
pub struct Store {
    raw: *mut ffi::sc_store,
    ctx: Ctx,
}

impl Store {
    /// Open with a page cache budget in bytes (0: the default 64 MiB).
    pub fn open(path: &Path, mem_budget: usize) -> Result<Store> {
        let ctx = Ctx::new()?;
        let p = cpath(path)?;
        let o = open_opts(mem_budget);
        let mut raw = ptr::null_mut();
        ctx.check(unsafe { ffi::sc_store_open(ctx.0, p.as_ptr(), &o, &mut raw) })?;
        Ok(Store { raw, ctx })
    }

    pub fn info(&self) -> ffi::sc_store_info {
        let mut i = unsafe { std::mem::zeroed() };
        unsafe { ffi::sc_store_get_info(self.raw, &mut i) };
        i
    }

    /// A table store's footprint table; None for a page store.
    pub fn table(&self) -> Option<ffi::sc_table_info> {
        let mut t = ffi::sc_table_info::default();
        unsafe { ffi::sc_store_table_info(self.raw, &mut t) };
        table_info(t)
    }

    fn map(&self, view: Option<&str>) -> Result<ffi::sc_view_map> {
        let mut m = ffi::sc_view_map { perm: [0, 1, 2], sign: [1, 1, 1], reversed: 0 };
        if let Some(v) = view {
            let c = CString::new(v).unwrap_or_default();
            let st = if v.len() == 2 && (v.starts_with('+') || v.starts_with('-')) {
                unsafe { ffi::sc_store_map_axis(self.raw, c.as_ptr(), &mut m) }
            } else {
                unsafe { ffi::sc_view_map_parse(self.ctx.0, c.as_ptr(), &mut m) }
            };
            self.ctx.check(st)?;
        }
        Ok(m)
    }

    /// Full render from the store, through a view ("-x", "-y,x,z") or its own.
    pub fn render(&self, coeffs: &[f64], view: Option<&str>) -> Result<Image> {
        self.render_progress(coeffs, view, None)
    }

    /// [`Store::render`], reporting to `progress`.
    pub fn render_with_progress(&self, coeffs: &[f64], view: Option<&str>, progress: Progress)
                                -> Result<Image> {
        self.render_progress(coeffs, view, Some(progress))
    }

    fn render_progress(&self, coeffs: &[f64], view: Option<&str>, progress: Option<Progress>)
                       -> Result<Image> {
        let i = self.info();
        let n = i.dims.iter().map(|&d| d as usize).product::<usize>();
        if coeffs.len() != n {
            return Err(Error { status: 1, message: format!(
                "{} coefficients; the store's mesh is {:?}", coeffs.len(), i.dims) });
        }
        let m = self.map(view)?;
        let img = Image::new(i.camera.width, i.camera.height)?;
        let mut o = unsafe { std::mem::zeroed::<ffi::sc_store_render_opts>() };
        unsafe { ffi::sc_store_render_opts_init(&mut o) };
        o.map = &m;
        watched(progress, |f, user| {
            o.progress = f;
            o.progress_user = user;
            self.ctx.check(unsafe { ffi::sc_store_render_with(self.raw, coeffs.as_ptr(), &o, img.raw) })
        })?;
        Ok(img)
    }

    /// The stored footprint of coefficient (i, j, k).
    pub fn footprint(&self, i: i32, j: i32, k: i32) -> Result<Vec<ffi::sc_store_entry>> {
        let mut n = 0usize;
        let st = unsafe { ffi::sc_store_footprint(self.raw, i, j, k, ptr::null_mut(), 0, &mut n) };
        if st != ffi::SC_OK && !(st == ffi::SC_RANGE && n > 0) {
            return Err(self.ctx.err(st));
        }
        unsafe { ffi::sc_context_error(self.ctx.0, ptr::null_mut()) };
        let mut v = vec![ffi::sc_store_entry::default(); n];
        self.ctx.check(unsafe { ffi::sc_store_footprint(self.raw, i, j, k, v.as_mut_ptr(), n, &mut n) })?;
        Ok(v)
    }
}

impl Drop for Store {
    fn drop(&mut self) {
        unsafe { ffi::sc_store_close(self.raw) }
    }
}
// Store reads (footprints, renders) are thread-safe in C.
unsafe impl Send for Store {}
unsafe impl Sync for Store {}

/// A sculpting session borrowing the stores it reads.
pub struct Session<'s> {
    raw: *mut ffi::sc_session,
    ctx: Ctx,
    dims: [i32; 3],
    progress: Option<Held>, /* of the later calls (set_progress) */
    _stores: PhantomData<&'s Store>,
}

/// A brush (docs/sessions.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BrushOp {
    Add = 0,
    Sub = 1,
    Smooth = 2,
    Set = 3,
}

/// One coefficient edit.
#[derive(Clone, Copy, Debug)]
pub enum Edit {
    Set(i32, i32, i32, f64),
    Add(i32, i32, i32, f64),
}

fn session_opts(surface: Option<Surface>) -> ffi::sc_session_opts {
    let mut o = unsafe { std::mem::zeroed::<ffi::sc_session_opts>() };
    unsafe { ffi::sc_session_opts_init(&mut o) };
    if let Some(s) = surface {
        o.shading = 1;
        o.surface = s.raw();
    }
    o
}

impl<'s> Session<'s> {
    /// On a store, starting from coeffs (copied).
    pub fn new(store: &'s Store, coeffs: &[f64], iso: Option<f64>) -> Result<Session<'s>> {
        Session::new_lit(store, coeffs, iso.map(Surface::at))
    }

    /// On a store, with a surface lit as `surface` says (None: no shading).
    pub fn new_lit(store: &'s Store, coeffs: &[f64], surface: Option<Surface>)
                   -> Result<Session<'s>> {
        Session::on_store(store, coeffs, surface, None)
    }

    /// [`Session::new_lit`], its initial render reporting to `progress`
    /// (false cancels: no session).
    pub fn new_with_progress(store: &'s Store, coeffs: &[f64], surface: Option<Surface>,
                             progress: Progress) -> Result<Session<'s>> {
        Session::on_store(store, coeffs, surface, Some(progress))
    }

    fn on_store(store: &'s Store, coeffs: &[f64], surface: Option<Surface>,
                progress: Option<Progress>) -> Result<Session<'s>> {
        let ctx = Ctx::new()?;
        let i = store.info();
        if coeffs.len() != i.dims.iter().map(|&d| d as usize).product::<usize>() {
            return Err(Error { status: 1, message: "coefficients do not match the store's mesh".into() });
        }
        let mut o = session_opts(surface);
        let mut raw = ptr::null_mut();
        watched(progress, |f, user| {
            o.progress = f;
            o.progress_user = user;
            ctx.check(unsafe { ffi::sc_session_create(ctx.0, store.raw, coeffs.as_ptr(), &o, &mut raw) })
        })?;
        Ok(Session::made(raw, ctx, i.dims))
    }

    /// The one-call progress given at creation is forgotten: later calls
    /// report to set_progress's.
    fn made(raw: *mut ffi::sc_session, ctx: Ctx, dims: [i32; 3]) -> Session<'s> {
        unsafe { ffi::sc_session_set_progress(raw, None, ptr::null_mut()) };
        Session { raw, ctx, dims, progress: None, _stores: PhantomData }
    }

    /// Storeless: footprints found at each edit (from the view's footprint
    /// table for interior coefficients of an orthographic view, otherwise
    /// integrated exactly).
    pub fn storeless(vol: &Volume, cam: &Camera, iso: Option<f64>) -> Result<Session<'s>> {
        Session::storeless_lit(vol, cam, iso.map(Surface::at))
    }

    /// Storeless, with a surface lit as `surface` says.
    pub fn storeless_lit(vol: &Volume, cam: &Camera, surface: Option<Surface>)
                         -> Result<Session<'s>> {
        Session::without_store(vol, cam, surface, None)
    }

    /// [`Session::storeless_lit`], its initial render reporting to `progress`.
    pub fn storeless_with_progress(vol: &Volume, cam: &Camera, surface: Option<Surface>,
                                   progress: Progress) -> Result<Session<'s>> {
        Session::without_store(vol, cam, surface, Some(progress))
    }

    fn without_store(vol: &Volume, cam: &Camera, surface: Option<Surface>,
                     progress: Option<Progress>) -> Result<Session<'s>> {
        let ctx = Ctx::new()?;
        let mut o = session_opts(surface);
        let mut raw = ptr::null_mut();
        watched(progress, |f, user| {
            o.progress = f;
            o.progress_user = user;
            ctx.check(unsafe { ffi::sc_session_create_storeless(ctx.0, vol.raw, cam.raw, &o, &mut raw) })
        })?;
        Ok(Session::made(raw, ctx, vol.dims))
    }

    /// Progress and cancel of the later edits, brushes and added views
    /// (None: none): the closure gets the fraction done and returns false
    /// to cancel; a cancelled call fails with [`CANCELLED`] and changes
    /// nothing.
    pub fn set_progress(&mut self, progress: Option<Box<dyn FnMut(f64) -> bool + Send>>) {
        let mut held = progress.map(Held::new);
        let (f, user) = held.as_mut().map_or((None, ptr::null_mut()), |h| h.raw());
        unsafe { ffi::sc_session_set_progress(self.raw, f, user) };
        self.progress = held; /* the old one is dropped after C let go of it */
    }

    /// A call that may report to the session's progress: its panic resumed.
    fn reporting<R>(&mut self, r: R) -> R {
        if let Some(h) = self.progress.as_mut() {
            h.resume();
        }
        r
    }

    /// One atomic batch; returns the dirty rectangle of view 0.
    pub fn edit(&mut self, edits: &[Edit]) -> Result<ffi::sc_rect> {
        let e: Vec<ffi::sc_edit> = edits
            .iter()
            .map(|e| match *e {
                Edit::Set(i, j, k, v) => ffi::sc_edit { op: ffi::SC_EDIT_SET, i, j, k, value: v },
                Edit::Add(i, j, k, v) => ffi::sc_edit { op: ffi::SC_EDIT_ADD, i, j, k, value: v },
            })
            .collect();
        let mut r = ffi::sc_rect::default();
        let st = unsafe { ffi::sc_session_edit(self.raw, e.as_ptr(), e.len(), &mut r) };
        self.reporting(self.ctx.check(st))?;
        Ok(r)
    }

    /// One coefficient, without building a batch.
    pub fn add1(&mut self, i: i32, j: i32, k: i32, delta: f64) -> Result<ffi::sc_rect> {
        let e = ffi::sc_edit { op: ffi::SC_EDIT_ADD, i, j, k, value: delta };
        let mut r = ffi::sc_rect::default();
        let st = unsafe { ffi::sc_session_edit(self.raw, &e, 1, &mut r) };
        self.reporting(self.ctx.check(st))?;
        Ok(r)
    }

    pub fn brush(&mut self, op: BrushOp, center: [f64; 3], radius: f64, amount: f64)
                 -> Result<ffi::sc_rect> {
        let b = ffi::sc_brush { op: op as c_int, center, radius, amount };
        let mut r = ffi::sc_rect::default();
        let st = unsafe { ffi::sc_session_brush(self.raw, &b, &mut r) };
        self.reporting(self.ctx.check(st))?;
        Ok(r)
    }

    /// Keep another view current: a store through an axis ("-x") or a map.
    pub fn add_view(&mut self, store: &'s Store, view: Option<&str>) -> Result<i32> {
        let m = store.map(view)?;
        let mut idx: c_int = -1;
        let st = unsafe { ffi::sc_session_add_view(self.raw, store.raw, &m, &mut idx) };
        self.reporting(self.ctx.check(st))?;
        Ok(idx)
    }

    /// A copy of view `view`'s current image.
    pub fn image(&self, view: i32) -> Result<Image> {
        let (mut w, mut h) = (0, 0);
        unsafe { ffi::sc_session_view_size(self.raw, view, &mut w, &mut h) };
        if w == 0 {
            return Err(Error { status: 3, message: format!("no view {}", view) });
        }
        let img = Image::new(w, h)?;
        self.ctx.check(unsafe { ffi::sc_session_view_image(self.raw, view, img.raw) })?;
        Ok(img)
    }

    /// The union of the rectangles the edits changed in `view` since the
    /// last call (empty: x0 >= x1); the record starts again.
    pub fn take_dirty(&mut self, view: i32) -> ffi::sc_rect {
        let mut r = ffi::sc_rect::default();
        unsafe { ffi::sc_session_take_dirty(self.raw, view, &mut r) };
        r
    }

    /// Gray Y and interleaved RGB of `rect` in `view`, derived straight
    /// from the session's planes (a frame costs its dirty rectangle, not
    /// the image); `rect`-sized, row-major.  The same values as the whole
    /// image's display there; `display.sigma` must be finite and >= 0.
    pub fn display(&self, view: i32, rect: ffi::sc_rect, display: &Display)
                   -> Result<(Vec<f32>, Vec<f32>)> {
        let w = (rect.x1 - rect.x0).max(0) as usize;
        let h = (rect.y1 - rect.y0).max(0) as usize;
        let mut y = vec![0f32; w * h];
        let mut rgb = vec![0f32; 3 * w * h];
        let d = display.raw();
        self.ctx.check(unsafe {
            ffi::sc_session_view_display(self.raw, view, &rect, &d, ptr::null_mut(), y.as_mut_ptr(),
                                         rgb.as_mut_ptr())
        })?;
        Ok((y, rgb))
    }

    /// What [`Session::display`] blends, in doubles, for a host that
    /// colours on its own: the gray value Y and the shade S where the ray
    /// met the surface (NaN elsewhere, everywhere without shading).  Per
    /// channel, RGB = clamp01(blend color S + (1 - blend) Y) where S is a
    /// number, clamp01((1 - blend) Y) where not in a shaded view, Y without
    /// shading: evaluated as written, then rounded to f32, the bits of
    /// [`Session::display`].
    pub fn display_planes(&self, view: i32, rect: ffi::sc_rect, sigma: f64,
                          window: Option<(f64, f64)>) -> Result<(Vec<f64>, Vec<f64>)> {
        let w = (rect.x1 - rect.x0).max(0) as usize;
        let h = (rect.y1 - rect.y0).max(0) as usize;
        let (mut y, mut s) = (vec![0f64; w * h], vec![0f64; w * h]);
        let d = Display { sigma, window, ..Display::default() }.raw();
        self.ctx.check(unsafe {
            ffi::sc_session_view_display_planes(self.raw, view, &rect, &d, y.as_mut_ptr(),
                                                s.as_mut_ptr())
        })?;
        Ok((y, s))
    }

    /// Keep every view's coloured image as well (docs/sessions.md): each
    /// edit, undo and redo integrates again the rays whose tau changed, so
    /// [`Session::color`] equals [`render_color`] of the current
    /// coefficients to rounding (within the two error estimates where an
    /// adaptive choice falls the other way).  None turns it off.  The
    /// transfer function is copied.
    pub fn set_color(&mut self, color: Option<(&Transfer, &ColorOptions)>) -> Result<()> {
        match color {
            None => self.ctx.check(unsafe { ffi::sc_session_set_color(self.raw, ptr::null()) }),
            Some((tf, o)) => {
                let flat: Vec<f64> = tf.rgb.iter().flatten().copied().collect();
                let mut raw_tf =
                    ffi::sc_transfer { n: 0, q: ptr::null(), rgb: ptr::null(), opacity: 1.0 };
                let co = color_raw(tf, &flat, o, &mut raw_tf);
                self.ctx.check(unsafe { ffi::sc_session_set_color(self.raw, &co) })
            }
        }
    }
    /// Colour as [`Session::set_color`], the emission from a colour volume
    /// (R, G, B volumes on the session's mesh, as [`render_color_volume`]).
    /// The session reads them at every edit, so they are borrowed for its
    /// lifetime; edits change the density, the colours stay.
    pub fn set_color_volume(&mut self, rgb: [&'s Volume; 3], o: &ColorOptions) -> Result<()> {
        let mut co = color_opts(o);
        co.color = [rgb[0].raw as *const _, rgb[1].raw as *const _, rgb[2].raw as *const _];
        self.ctx.check(unsafe { ffi::sc_session_set_color(self.raw, &co) })
    }
    /// RGBA and error estimates of `rect` of view `view`'s coloured image.
    pub fn color(&self, view: i32, rect: Rect) -> Result<(Vec<f64>, Vec<f64>)> {
        let w = (rect.x1 - rect.x0).max(0) as usize;
        let h = (rect.y1 - rect.y0).max(0) as usize;
        let (mut rgba, mut err) = (vec![0f64; 4 * w * h], vec![0f64; w * h]);
        self.ctx.check(unsafe {
            ffi::sc_session_view_color(self.raw, view, &rect, rgba.as_mut_ptr(), err.as_mut_ptr())
        })?;
        Ok((rgba, err))
    }

    /// Keep an undo history of at most `max_bytes` (0: none, the default).
    /// Undo and redo then write the recorded values back: the session
    /// returns to the same bits (docs/sessions.md, Undo and redo).
    pub fn set_history(&mut self, max_bytes: usize) -> Result<()> {
        self.ctx.check(unsafe { ffi::sc_session_set_history(self.raw, max_bytes) })
    }
    /// The edits and brushes until [`Session::end_step`] are one undo step.
    pub fn begin_step(&mut self) {
        unsafe { ffi::sc_session_step_begin(self.raw) }
    }
    pub fn end_step(&mut self) {
        unsafe { ffi::sc_session_step_end(self.raw) }
    }
    /// Undo the last step; view 0's changed rectangle.
    pub fn undo(&mut self) -> Result<ffi::sc_rect> {
        let mut r = ffi::sc_rect::default();
        self.ctx.check(unsafe { ffi::sc_session_undo(self.raw, &mut r) })?;
        Ok(r)
    }
    /// Redo the step undo last took back.
    pub fn redo(&mut self) -> Result<ffi::sc_rect> {
        let mut r = ffi::sc_rect::default();
        self.ctx.check(unsafe { ffi::sc_session_redo(self.raw, &mut r) })?;
        Ok(r)
    }
    /// Undo and redo steps available, bytes held and the budget.
    pub fn history(&self) -> HistoryInfo {
        let mut h = ffi::sc_history_info::default();
        unsafe { ffi::sc_session_get_history(self.raw, &mut h) };
        h
    }

    /// The current coefficients (borrowed until the next edit).
    pub fn coeffs(&self) -> &[f64] {
        let n = self.dims.iter().map(|&d| d as usize).product();
        unsafe { std::slice::from_raw_parts(ffi::sc_session_coeffs(self.raw), n) }
    }

    pub fn stats(&self) -> ffi::sc_session_stats {
        let mut s = ffi::sc_session_stats::default();
        unsafe { ffi::sc_session_get_stats(self.raw, &mut s) };
        s
    }

    /// The footprint table a view takes interior footprints from (its
    /// store's, or its own when storeless and orthographic); None if none.
    pub fn table(&self, view: i32) -> Result<Option<ffi::sc_table_info>> {
        let mut t = ffi::sc_table_info::default();
        self.ctx.check(unsafe { ffi::sc_session_view_table(self.raw, view, &mut t) })?;
        Ok(table_info(t))
    }
}

impl Drop for Session<'_> {
    fn drop(&mut self) {
        unsafe { ffi::sc_session_destroy(self.raw) }
    }
}
// One thread at a time: it may move between threads, not be shared.
unsafe impl Send for Session<'_> {}

/// Read a .npy file (float32 or float64, 3 dims) as C-order f64.
pub fn npy_read(path: &Path) -> Result<(Vec<f64>, [i64; 3])> {
    let ctx = Ctx::new()?;
    let p = cpath(path)?;
    let mut data: *mut f64 = ptr::null_mut();
    let mut dims = [0i64; 3];
    ctx.check(unsafe { ffi::sc_npy_read(ctx.0, p.as_ptr(), &mut data, dims.as_mut_ptr()) })?;
    let n = (dims[0] * dims[1] * dims[2]) as usize;
    let v = unsafe { std::slice::from_raw_parts(data, n) }.to_vec();
    unsafe { ffi::sc_free(ctx.0, data as *mut _) };
    Ok((v, dims))
}

/// Write a float64 .npy atomically (temporary file, then rename).
pub fn npy_write(path: &Path, data: &[f64], dims: [i64; 3]) -> Result<()> {
    let ctx = Ctx::new()?;
    let p = cpath(path)?;
    if data.len() as i64 != dims.iter().product::<i64>() {
        return Err(Error { status: 1, message: "data length does not match dims".into() });
    }
    ctx.check(unsafe { ffi::sc_npy_write(ctx.0, p.as_ptr(), data.as_ptr(), 3, dims.as_ptr()) })
}
