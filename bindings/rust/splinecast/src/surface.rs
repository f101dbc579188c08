//! The iso-surface, its lighting, the projections and the display
//! (docs/shading.md).

use splinecast_sys as ffi;
use std::os::raw::c_int;

/// Where the light comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A directional key light toward `[dx, dy, dz]` in the camera frame
    /// (x right, y up, z toward the viewer); the default is `[-1, 1, 2]`.
    Key([f64; 3]),
    /// A light at the eye, along each ray.
    Head,
}

/// The iso-surface and how it is lit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// The level q0.
    pub iso: f64,
    /// `false`: the first q >= iso; `true`: the first q <= iso.
    pub below: bool,
    /// A ray entering D inside the solid hits D's face.
    pub caps: bool,
    pub light: Light,
    pub ambient: f64,
    pub diffuse: f64,
    pub specular: f64,
    pub shininess: f64,
    pub two_sided: bool,
}

impl Default for Surface {
    /// The library's defaults (`sc_surface_init`).
    fn default() -> Surface {
        let mut s = unsafe { std::mem::zeroed::<ffi::sc_surface>() };
        unsafe { ffi::sc_surface_init(&mut s) };
        Surface {
            iso: s.iso,
            below: s.below != 0,
            caps: s.caps != 0,
            light: Light::Key(s.light),
            ambient: s.ambient,
            diffuse: s.diffuse,
            specular: s.specular,
            shininess: s.shininess,
            two_sided: s.two_sided != 0,
        }
    }
}

impl Surface {
    /// The defaults at level `iso`.
    pub fn at(iso: f64) -> Surface {
        Surface { iso, ..Surface::default() }
    }

    pub(crate) fn raw(&self) -> ffi::sc_surface {
        let (headlight, light) = match self.light {
            Light::Key(l) => (0, l),
            Light::Head => (1, [0.0, 0.0, 1.0]),
        };
        ffi::sc_surface {
            iso: self.iso,
            below: self.below as c_int,
            caps: self.caps as c_int,
            headlight,
            light,
            ambient: self.ambient,
            diffuse: self.diffuse,
            specular: self.specular,
            shininess: self.shininess,
            two_sided: self.two_sided as c_int,
        }
    }
}

/// What a render finds besides tau.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Extremum {
    #[default]
    None,
    /// The exact maximum of q along each ray (MIP).
    Max,
    /// The exact minimum (MinIP).
    Min,
}

impl Extremum {
    pub(crate) fn raw(self) -> c_int {
        match self {
            Extremum::None => ffi::SC_EXTREMUM_NONE,
            Extremum::Max => ffi::SC_EXTREMUM_MAX,
            Extremum::Min => ffi::SC_EXTREMUM_MIN,
        }
    }
}

/// Options of a direct render.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderOptions {
    /// `Some`: find and shade the iso-surface.
    pub surface: Option<Surface>,
    pub extremum: Extremum,
    /// 0: one thread per CPU.
    pub threads: i32,
}

impl RenderOptions {
    pub(crate) fn raw(&self) -> ffi::sc_render_opts {
        let mut o = unsafe { std::mem::zeroed::<ffi::sc_render_opts>() };
        unsafe { ffi::sc_render_opts_init(&mut o) };
        if let Some(s) = &self.surface {
            o.shading = 1;
            o.surface = s.raw();
        }
        o.extremum = self.extremum.raw();
        o.threads = self.threads;
        o
    }
}

/// How display values are made from an image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Display {
    /// Density scale of T = exp(-sigma tau).
    pub sigma: f64,
    /// Weight of the lit surface in R, G, B.
    pub blend: f64,
    /// Window/level `(lo, hi)`: gray = (v - lo) / (hi - lo), clamped.
    pub window: Option<(f64, f64)>,
    /// Surface colour.
    pub color: [f64; 3],
}

impl Default for Display {
    fn default() -> Display {
        Display { sigma: 1.0, blend: 0.7, window: None, color: [1.0, 1.0, 1.0] }
    }
}

impl Display {
    pub(crate) fn raw(&self) -> ffi::sc_display {
        let mut d = unsafe { std::mem::zeroed::<ffi::sc_display>() };
        unsafe { ffi::sc_display_init(&mut d) };
        d.sigma = self.sigma;
        d.blend = self.blend;
        if let Some((lo, hi)) = self.window {
            d.window = [lo, hi];
        }
        d.color = self.color;
        d
    }
}
