// The library's display rule on the two doubles of each pixel (the gray
// value Y and the shade S, NaN where the ray met no surface), evaluated as
// the library evaluates it and quantized as its PNG writer does, so that a
// canvas pixel equals the pixel of `splinecast render --png`.
const f32 = Math.fround;

function clamp01(v) {
  return v > 0 ? (v < 1 ? v : 1) : 0; // NaN -> 0
}

// The PNG writer: float v clamped, then (unsigned char)(v * 255.0f + 0.5f).
export function byteOf(v) {
  const f = clamp01(f32(clamp01(v)));
  return Math.trunc(f32(f32(f * 255) + 0.5));
}

// Colour rect (x0, y0, w, h) of a view into rgba (its ImageData's data,
// width W) from the view's planes Y and S (W-wide rows).  blend in [0, 1],
// color three numbers, shaded whether the view has a surface at all.
export function colourRect(rgba, W, Y, S, x0, y0, w, h, shaded, blend, color) {
  const keep = 1.0 - blend;
  const [cr, cg, cb] = color;
  for (let row = y0; row < y0 + h; row++) {
    for (let col = x0; col < x0 + w; col++) {
      const p = row * W + col, o = 4 * p, y = Y[p];
      if (!shaded) {
        const g = byteOf(y);
        rgba[o] = rgba[o + 1] = rgba[o + 2] = g;
      } else {
        const s = S[p];
        if (s !== s) { // NaN: no surface on this ray
          const g = byteOf(keep * y);
          rgba[o] = rgba[o + 1] = rgba[o + 2] = g;
        } else {
          rgba[o] = byteOf(blend * cr * s + keep * y);
          rgba[o + 1] = byteOf(blend * cg * s + keep * y);
          rgba[o + 2] = byteOf(blend * cb * s + keep * y);
        }
      }
      rgba[o + 3] = 255;
    }
  }
}

// A coloured frame (emission and absorption): rgb holds R, G, B doubles a
// pixel of the rectangle (x0, y0, w, h), quantized as the PNG writer does.
export function colourRGB(rgba, W, rgb, x0, y0, w, h) {
  for (let r = 0; r < h; r++) {
    for (let c = 0; c < w; c++) {
      const i = 3 * (r * w + c), o = 4 * ((y0 + r) * W + x0 + c);
      rgba[o] = byteOf(rgb[i]);
      rgba[o + 1] = byteOf(rgb[i + 1]);
      rgba[o + 2] = byteOf(rgb[i + 2]);
      rgba[o + 3] = 255;
    }
  }
}

