//! Surfaces, light, projections and display through the safe API
//! (docs/shading.md), against closed forms.
mod common;
use common::{max_abs_diff, values};
use splinecast::*;

/// Coefficients of q(p) = 100 - |p - c|^2 (cubic B-splines reproduce
/// quadratics: t^2 = sum ((i + 2)^2 - 1/3) B_i(t)).
fn quadratic(n: usize, c: [f64; 3]) -> Vec<f64> {
    let mut p = Vec::with_capacity(n * n * n);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let d = [i as f64 + 2.0 - c[0], j as f64 + 2.0 - c[1], k as f64 + 2.0 - c[2]];
                p.push(100.0 - d.iter().map(|x| x * x - 1.0 / 3.0).sum::<f64>());
            }
        }
    }
    p
}

#[test]
fn mip_of_a_quadratic_is_its_closed_form() {
    let c = [10.3, 9.8, 10.6];
    let p = quadratic(18, c);
    let vol = Volume::new(&p, [18, 18, 18], 4).unwrap();
    let cam = Camera::axis(&vol, "+z", 24, 24).unwrap();
    let img = render_with(&vol, &cam, &RenderOptions { extremum: Extremum::Max, ..Default::default() })
        .unwrap();
    assert_eq!(img.has_extremum(), Extremum::Max);
    let info = cam.info();
    let (mut seen, mut worst) = (0, 0.0f64);
    for row in 0..24 {
        for col in 0..24 {
            let px = row * 24 + col;
            if img.alpha()[px] == 0.0 {
                continue;
            }
            // +z rays: x, y fixed, the maximum over z in [3, 18] at z = c_z
            let x = info.center[0] + ((col as f64 + 0.5) - 12.0) * info.pixel_size * info.right[0]
                - ((row as f64 + 0.5) - 12.0) * info.pixel_size * info.upv[0];
            let y = info.center[1] + ((col as f64 + 0.5) - 12.0) * info.pixel_size * info.right[1]
                - ((row as f64 + 0.5) - 12.0) * info.pixel_size * info.upv[1];
            let want = 100.0 - (x - c[0]).powi(2) - (y - c[1]).powi(2);
            worst = worst.max((img.extremum()[px] - want).abs());
            seen += 1;
        }
    }
    assert!(seen > 300 && worst <= 1e-9, "{seen} {worst}");
}

#[test]
fn iso_below_on_the_negation_and_the_headlight() {
    let p = values(12 * 12 * 12, 3);
    let neg: Vec<f64> = p.iter().map(|v| -v).collect();
    let (a, b) = (Volume::new(&p, [12, 12, 12], 4).unwrap(), Volume::new(&neg, [12, 12, 12], 4).unwrap());
    let ca = Camera::axis(&a, "-x", 20, 20).unwrap();
    let cb = Camera::axis(&b, "-x", 20, 20).unwrap();
    let above = Surface { light: Light::Key([1.0, 2.0, 0.5]), ..Surface::at(55.0) };
    let below = Surface { iso: -55.0, below: true, ..above };
    let ia = render_with(&a, &ca, &RenderOptions { surface: Some(above), ..Default::default() }).unwrap();
    let ib = render_with(&b, &cb, &RenderOptions { surface: Some(below), ..Default::default() }).unwrap();
    assert!(ia.z().iter().filter(|z| z.is_finite()).count() > 50);
    assert_eq!(ia.z(), ib.z());
    assert!(max_abs_diff(ia.shade(), ib.shade()) <= 1e-12);
    // the headlight with the paper's terms: shade = 0.15 + 0.85 (n . -d), d = -x
    let head = Surface { light: Light::Head, ambient: 0.15, diffuse: 0.85, specular: 0.0, ..Surface::at(55.0) };
    let ih = render_with(&a, &ca, &RenderOptions { surface: Some(head), ..Default::default() }).unwrap();
    for px in 0..400 {
        if ih.z()[px].is_finite() {
            let want = 0.15 + 0.85 * ih.normal()[3 * px].max(0.0);
            assert!((ih.shade()[px] - want).abs() <= 1e-12);
        }
    }
    // the display stays in [0, 1] and follows the window
    let (_, y, rgb) = ia.display(&Display { window: Some((10.0, 20.0)), ..Display::default() });
    assert!(y.iter().chain(rgb.iter()).all(|v| (0.0..=1.0).contains(v)));
    for px in 0..400 {
        let want = ((ia.tau()[px] - 10.0) / 10.0).clamp(0.0, 1.0);
        assert!((y[px] as f64 - want).abs() <= 1e-6);
    }
    let t = otsu(&p).unwrap();
    assert!(t > 0.0 && t < 100.0);
}
