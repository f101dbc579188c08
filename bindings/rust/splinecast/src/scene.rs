//! Scenes of several placed patches (docs/scenes.md), with the `scenes`
//! feature: direct render, one store over all patches, sculpting sessions
//! whose edits name (patch, i, j, k) and whose brushes reach every patch.
use super::*;

/// Which way rays find their patches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RaySetup {
    /// Embree from 8 patches on, when built with it.
    Auto = 0,
    /// Test every patch.
    Plain = 1,
    /// Embree (an error when built without it).
    Embree = 2,
}

/// Whether the library was built with Embree.
pub fn have_embree() -> bool {
    unsafe { ffi::sc_scene_have_embree() != 0 }
}

/// Patches, each with its own coefficients (copied in), orders, domain and
/// placement.
pub struct Scene {
    raw: *mut ffi::sc_scene,
    ctx: Arc<Ctx>, /* shared with the cameras made in it */
}

impl Scene {
    /// An empty scene.
    pub fn new() -> Result<Scene> {
        let ctx = Ctx::new()?;
        let mut raw = ptr::null_mut();
        ctx.check(unsafe { ffi::sc_scene_create(ctx.0, &mut raw) })?;
        Ok(Scene { raw, ctx: Arc::new(ctx) })
    }

    /// Read a scene file (JSON); errors name the file, the key and why.
    pub fn load(path: &Path) -> Result<Scene> {
        let ctx = Ctx::new()?;
        let p = cpath(path)?;
        let mut raw = ptr::null_mut();
        ctx.check(unsafe { ffi::sc_scene_load(ctx.0, p.as_ptr(), &mut raw) })?;
        Ok(Scene { raw, ctx: Arc::new(ctx) })
    }

    /// Add a patch (its coefficients are copied); its index.
    pub fn add(&mut self, vol: &Volume) -> Result<i32> {
        let mut d = vol.desc();
        d.copy_coeffs = 1;
        let mut index = -1;
        self.ctx.check(unsafe { ffi::sc_scene_add_patch(self.raw, &d, &mut index) })?;
        Ok(index)
    }

    /// Give patch `p` a colour volume: its R, G and B coefficients, each
    /// as many as the patch's and in the same order (copied); None takes it
    /// away.  [`Scene::render_color_volumes`] emits them.
    pub fn set_patch_color(&mut self, p: i32, rgb: Option<[&[f64]; 3]>) -> Result<()> {
        match rgb {
            None => self.ctx.check(unsafe {
                ffi::sc_scene_set_patch_color(self.raw, p, std::ptr::null())
            }),
            Some(c) => {
                let want = unsafe { ffi::sc_scene_patch(self.raw, p) };
                if want.is_null() {
                    return Err(Error { status: ffi::SC_RANGE,
                                       message: format!("patch {} of {}", p, self.len()) });
                }
                let mut d = unsafe { std::mem::zeroed::<ffi::sc_volume_desc>() };
                unsafe { ffi::sc_volume_get_desc(want, &mut d) };
                let n = d.dims.iter().map(|&x| x as usize).product::<usize>();
                if c.iter().any(|ch| ch.len() != n) {
                    return Err(Error { status: ffi::SC_INVALID_ARGUMENT,
                                       message: format!("patch {}: each colour channel has {} \
                                                         values", p, n) });
                }
                let ptrs = [c[0].as_ptr(), c[1].as_ptr(), c[2].as_ptr()];
                self.ctx.check(unsafe { ffi::sc_scene_set_patch_color(self.raw, p, ptrs.as_ptr()) })
            }
        }
    }

    pub fn patch_has_color(&self, p: i32) -> bool {
        unsafe { ffi::sc_scene_patch_has_color(self.raw, p) != 0 }
    }

    pub fn len(&self) -> usize {
        unsafe { ffi::sc_scene_patch_count(self.raw) as usize }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A camera framing the world box of every patch.
    pub fn camera(&self, spec: &CameraSpec) -> Result<Camera> {
        let d = spec.desc()?;
        let mut raw = ptr::null_mut();
        self.ctx.check(unsafe { ffi::sc_scene_camera(self.raw, &d, &mut raw) })?;
        Ok(Camera { raw, _ctx: Arc::clone(&self.ctx) })
    }

    /// Direct exact render: tau summed over patches, the nearest hit.
    pub fn render(&self, cam: &Camera, iso: Option<f64>, setup: RaySetup) -> Result<Image> {
        let o = RenderOptions { surface: iso.map(Surface::at), ..Default::default() };
        self.render_with(cam, &o, setup)
    }

    /// Direct exact render with every option (each patch's own surface and
    /// extremum: the nearest hit, the largest maximum).
    pub fn render_with(&self, cam: &Camera, opts: &RenderOptions, setup: RaySetup)
                       -> Result<Image> {
        self.render_progress(cam, opts, setup, None)
    }

    /// [`Scene::render_with`], reporting to `progress` (false cancels).
    pub fn render_with_progress(&self, cam: &Camera, opts: &RenderOptions, setup: RaySetup,
                                progress: Progress) -> Result<Image> {
        self.render_progress(cam, opts, setup, Some(progress))
    }

    fn render_progress(&self, cam: &Camera, opts: &RenderOptions, setup: RaySetup,
                       progress: Option<Progress>) -> Result<Image> {
        let info = cam.info();
        let img = Image::new(info.width, info.height)?;
        let mut o = opts.raw();
        watched(progress, |f, user| {
            o.progress = f;
            o.progress_user = user;
            self.ctx.check(unsafe {
                ffi::sc_scene_render(self.raw, cam.raw, &o, setup as c_int, img.raw)
            })
        })?;
        Ok(img)
    }

    /// Emission-absorption render through the patches ([`render_color`]'s
    /// model and outputs): each ray's chords front to back, each from the
    /// light the nearer ones left.  Where patches overlap their q adds,
    /// and the colour is the map of the sum.
    pub fn render_color(&self, cam: &Camera, tf: &Transfer, o: &ColorOptions, setup: RaySetup)
                        -> Result<(Vec<f64>, Vec<f64>)> {
        color_images(cam, tf, o, |co, rgba, err| {
            self.ctx.check(unsafe {
                ffi::sc_scene_render_color(self.raw, cam.raw, co, setup as c_int, rgba, err)
            })
        })
    }

    /// Emission-absorption render through the patches, each emitting its
    /// own colour volume ([`Scene::set_patch_color`]; every patch needs
    /// one, and they may touch but not overlap): (rgba, error estimate).
    pub fn render_color_volumes(&self, cam: &Camera, o: &ColorOptions, setup: RaySetup)
                                -> Result<(Vec<f64>, Vec<f64>)> {
        let info = cam.info();
        let n = info.width as usize * info.height as usize;
        let (mut rgba, mut err) = (vec![0f64; 4 * n], vec![0f64; n]);
        let co = color_opts(o);
        self.ctx.check(unsafe {
            ffi::sc_scene_render_color(self.raw, cam.raw, &co, setup as c_int, rgba.as_mut_ptr(),
                                       err.as_mut_ptr())
        })?;
        Ok((rgba, err))
    }

    /// One store over all patches for `cam` (no editable region).
    pub fn preprocess(&self, cam: &Camera, path: &Path, opts: &PreprocessOptions) -> Result<()> {
        self.preprocess_progress(cam, path, opts, None)
    }

    /// [`Scene::preprocess`], reporting to `progress`; a cancelled run
    /// leaves no file.
    pub fn preprocess_with_progress(&self, cam: &Camera, path: &Path, opts: &PreprocessOptions,
                                    progress: Progress) -> Result<()> {
        self.preprocess_progress(cam, path, opts, Some(progress))
    }

    fn preprocess_progress(&self, cam: &Camera, path: &Path, opts: &PreprocessOptions,
                           progress: Option<Progress>) -> Result<()> {
        let p = cpath(path)?;
        let mut o = opts.raw();
        watched(progress, |f, user| {
            o.progress = f;
            o.progress_user = user;
            self.ctx.check(unsafe { ffi::sc_scene_preprocess(self.raw, cam.raw, p.as_ptr(), &o) })
        })
    }
}

impl Drop for Scene {
    fn drop(&mut self) {
        unsafe { ffi::sc_scene_destroy(self.raw) }
    }
}
// Renders of one scene may run concurrently (C: the acceleration structure
// is built under a lock); adding patches needs &mut.
unsafe impl Send for Scene {}
unsafe impl Sync for Scene {}

/// An open scene store.
pub struct SceneStore {
    raw: *mut ffi::sc_scene_store,
    ctx: Ctx,
}

impl SceneStore {
    /// Open with a page cache budget in bytes (0: the default 64 MiB),
    /// shared among the patches.
    pub fn open(path: &Path, mem_budget: usize) -> Result<SceneStore> {
        let ctx = Ctx::new()?;
        let p = cpath(path)?;
        let o = open_opts(mem_budget);
        let mut raw = ptr::null_mut();
        ctx.check(unsafe { ffi::sc_scene_store_open(ctx.0, p.as_ptr(), &o, &mut raw) })?;
        Ok(SceneStore { raw, ctx })
    }

    /// The global number of each patch's first coefficient, then the total.
    pub fn numbering(&self) -> Vec<u64> {
        let n = unsafe { ffi::sc_scene_store_patch_count(self.raw) };
        (0..=n).map(|p| unsafe { ffi::sc_scene_store_first_coefficient(self.raw, p) }).collect()
    }

    /// tau from the store, the coefficients taken from `scene`.
    pub fn render(&self, scene: &Scene) -> Result<Image> {
        self.render_progress(scene, None)
    }

    /// [`SceneStore::render`], reporting to `progress` (each patch a share).
    pub fn render_with_progress(&self, scene: &Scene, progress: Progress) -> Result<Image> {
        self.render_progress(scene, Some(progress))
    }

    fn render_progress(&self, scene: &Scene, progress: Option<Progress>) -> Result<Image> {
        let mut i = unsafe { std::mem::zeroed::<ffi::sc_store_info>() };
        unsafe { ffi::sc_store_get_info(ffi::sc_scene_store_patch(self.raw, 0), &mut i) };
        let img = Image::new(i.camera.width, i.camera.height)?;
        let mut o = unsafe { std::mem::zeroed::<ffi::sc_store_render_opts>() };
        unsafe { ffi::sc_store_render_opts_init(&mut o) };
        watched(progress, |f, user| {
            o.progress = f;
            o.progress_user = user;
            self.ctx.check(unsafe { ffi::sc_scene_store_render_with(self.raw, scene.raw, &o, img.raw) })
        })?;
        Ok(img)
    }
}

impl Drop for SceneStore {
    fn drop(&mut self) {
        unsafe { ffi::sc_scene_store_close(self.raw) }
    }
}
unsafe impl Send for SceneStore {}
unsafe impl Sync for SceneStore {}

/// A sculpting session over a scene, borrowing the store it reads.
pub struct SceneSession<'s> {
    raw: *mut ffi::sc_scene_session,
    ctx: Ctx,
    progress: Option<Held>, /* of the later edits (set_progress) */
    _store: PhantomData<&'s SceneStore>,
}

impl<'s> SceneSession<'s> {
    /// On a scene store, from the scene's coefficients (copied).
    pub fn new(store: &'s SceneStore, scene: &Scene, iso: Option<f64>) -> Result<SceneSession<'s>> {
        let ctx = Ctx::new()?;
        let o = session_opts(iso.map(Surface::at));
        let mut raw = ptr::null_mut();
        ctx.check(unsafe {
            ffi::sc_scene_session_create(ctx.0, store.raw, scene.raw, &o, &mut raw)
        })?;
        Ok(SceneSession { raw, ctx, progress: None, _store: PhantomData })
    }

    /// Storeless: exact footprints per edit.
    pub fn storeless(scene: &Scene, cam: &Camera, iso: Option<f64>)
                     -> Result<SceneSession<'static>> {
        let ctx = Ctx::new()?;
        let o = session_opts(iso.map(Surface::at));
        let mut raw = ptr::null_mut();
        ctx.check(unsafe {
            ffi::sc_scene_session_create_storeless(ctx.0, scene.raw, cam.raw, &o, &mut raw)
        })?;
        Ok(SceneSession { raw, ctx, progress: None, _store: PhantomData })
    }

    /// Progress and cancel of the later edits and brushes (None: none), as
    /// [`Session::set_progress`]; a cancelled batch changes no patch.
    pub fn set_progress(&mut self, progress: Option<Box<dyn FnMut(f64) -> bool + Send>>) {
        let mut held = progress.map(Held::new);
        let (f, user) = held.as_mut().map_or((None, ptr::null_mut()), |h| h.raw());
        unsafe { ffi::sc_scene_session_set_progress(self.raw, f, user) };
        self.progress = held;
    }

    /// A call that may report to the session's progress: its panic resumed.
    fn reporting<R>(&mut self, r: R) -> R {
        if let Some(h) = self.progress.as_mut() {
            h.resume();
        }
        r
    }

    /// One atomic batch of (patch, edit); the dirty rectangle.
    pub fn edit(&mut self, edits: &[(i32, Edit)]) -> Result<ffi::sc_rect> {
        let e: Vec<ffi::sc_scene_edit> = edits
            .iter()
            .map(|&(patch, ed)| {
                let (op, i, j, k, value) = match ed {
                    Edit::Set(i, j, k, v) => (0, i, j, k, v),
                    Edit::Add(i, j, k, v) => (1, i, j, k, v),
                };
                ffi::sc_scene_edit { op, patch, i, j, k, value }
            })
            .collect();
        let mut r = ffi::sc_rect::default();
        let st = unsafe { ffi::sc_scene_session_edit(self.raw, e.as_ptr(), e.len(), &mut r) };
        self.reporting(self.ctx.check(st))?;
        Ok(r)
    }

    /// A world-space brush on every patch it reaches.
    pub fn brush(&mut self, op: BrushOp, center: [f64; 3], radius: f64, amount: f64)
                 -> Result<ffi::sc_rect> {
        let b = ffi::sc_brush { op: op as c_int, center, radius, amount };
        let mut r = ffi::sc_rect::default();
        let st = unsafe { ffi::sc_scene_session_brush(self.raw, &b, &mut r) };
        self.reporting(self.ctx.check(st))?;
        Ok(r)
    }

    /// A copy of the current image.
    pub fn image(&self) -> Result<Image> {
        let (mut w, mut h) = (0, 0);
        unsafe { ffi::sc_scene_session_size(self.raw, &mut w, &mut h) };
        let img = Image::new(w, h)?;
        self.ctx.check(unsafe { ffi::sc_scene_session_image(self.raw, img.raw) })?;
        Ok(img)
    }

    /// Patch `p`'s current coefficients (None if there is no such patch).
    pub fn coeffs(&self, patch: i32) -> Option<&[f64]> {
        let mut n = 0usize;
        let c = unsafe { ffi::sc_scene_session_coeffs(self.raw, patch, &mut n) };
        if c.is_null() {
            None
        } else {
            Some(unsafe { std::slice::from_raw_parts(c, n) })
        }
    }

    pub fn stats(&self) -> ffi::sc_session_stats {
        let mut s = ffi::sc_session_stats::default();
        unsafe { ffi::sc_scene_session_get_stats(self.raw, &mut s) };
        s
    }

    /// Keep a coloured image of the view as well ([`Scene::render_color`]'s
    /// model): each edit and brush integrates again, whole, the rays whose
    /// tau it changed, so [`SceneSession::color`] equals
    /// [`Scene::render_color`] of the current coefficients (overlapping
    /// patches: q adds).  On failure the colour the session had stays.
    /// None turns it off.  The transfer function is copied.
    pub fn set_color(&mut self, color: Option<(&Transfer, &ColorOptions)>) -> Result<()> {
        match color {
            None => self.ctx.check(unsafe {
                ffi::sc_scene_session_set_color(self.raw, std::ptr::null())
            }),
            Some((tf, o)) => {
                let flat: Vec<f64> = tf.rgb.iter().flatten().copied().collect();
                let mut raw_tf = ffi::sc_transfer {
                    n: 0,
                    q: std::ptr::null(),
                    rgb: std::ptr::null(),
                    opacity: 1.0,
                };
                let co = color_raw(tf, &flat, o, &mut raw_tf);
                self.ctx.check(unsafe { ffi::sc_scene_session_set_color(self.raw, &co) })
            }
        }
    }

    /// Keep a coloured image with no transfer function: each patch emits
    /// the colour volume its scene had when the session was made
    /// ([`Scene::set_patch_color`]; copied then, so edits change the
    /// density, not the colour).  Every patch needs one, and patches may
    /// touch, not overlap.  On failure the colour the session had stays.
    pub fn set_patch_colors(&mut self, o: &ColorOptions) -> Result<()> {
        let co = color_opts(o);
        self.ctx.check(unsafe { ffi::sc_scene_session_set_color(self.raw, &co) })
    }

    /// RGBA (4 a pixel) and error estimates of `rect` of the coloured image.
    pub fn color(&self, rect: Rect) -> Result<(Vec<f64>, Vec<f64>)> {
        let w = (rect.x1 - rect.x0).max(0) as usize;
        let h = (rect.y1 - rect.y0).max(0) as usize;
        let (mut rgba, mut err) = (vec![0f64; 4 * w * h], vec![0f64; w * h]);
        self.ctx.check(unsafe {
            ffi::sc_scene_session_color(self.raw, &rect, rgba.as_mut_ptr(), err.as_mut_ptr())
        })?;
        Ok((rgba, err))
    }
}

impl Drop for SceneSession<'_> {
    fn drop(&mut self) {
        unsafe { ffi::sc_scene_session_destroy(self.raw) }
    }
}
// Used by one thread at a time, as a session.
unsafe impl Send for SceneSession<'_> {}
