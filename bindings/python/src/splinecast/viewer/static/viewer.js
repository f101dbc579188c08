// The viewer page: one WebSocket to the server, frames painted as they
// come (dirty rectangles of binary planes, coloured here), the mouse turned
// into orbit / pan / zoom or brush strokes.  window.splinecastViewer is the
// surface automation drives: ready(), stats(), stroke(...), which run the
// same code the mouse does.
import { colourRect, colourRGB } from "./colour.js";

const $ = (id) => document.getElementById(id);
const token = new URLSearchParams(location.search).get("token") || "";
const HEADER = 40; // bytes: kind, flags, view, x0, y0, x1, y1, width, height, seq, pad
const FLAG_SHADE = 1, FLAG_PREVIEW = 2, FLAG_COLOR = 4;
const DEG_PER_PIXEL = 0.4;

let state = null;          // the server's last state message
let views = [];            // per view: {canvas, ctx, W, H, Y, S, image}
let mode = "blend";
let blend = 0.7;
let nextId = 1;
const pending = new Map(); // id -> {resolve, reject}
let readyResolve;
const readyPromise = new Promise((r) => { readyResolve = r; });
let frames = 0;
let previews = 0;          // preview frames painted
const latencies = [];      // edit-to-paint, ms, of applied stamps
let recentFrames = [];     // paint times, for fps

// -- the connection ---------------------------------------------------------

const ws = new WebSocket(`ws://${location.host}/ws?token=${encodeURIComponent(token)}`);
ws.binaryType = "arraybuffer";
ws.onmessage = (ev) => {
  if (typeof ev.data !== "string") { paint(ev.data); return; }
  const m = JSON.parse(ev.data);
  if (m.type === "state") { applyState(m); return; }
  if (m.type === "ready") { readyResolve(); settleRequest(m); return; }
  if (m.type === "error") {
    say(`error: ${m.error}`, true);
    const p = pending.get(m.id);
    if (p) { pending.delete(m.id); p.reject(new Error(m.error)); }
    return;
  }
  settleRequest(m);
};
ws.onclose = () => say("disconnected from the server", true);

function settleRequest(m) {
  const p = pending.get(m.id);
  if (p) { pending.delete(m.id); p.resolve(m); }
}

function request(msg) {
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve, reject });
    ws.send(JSON.stringify({ ...msg, id }));
  });
}

function say(text, error = false) {
  const el = $("message");
  el.textContent = text;
  el.className = error ? "error" : "";
}

// -- views and painting -----------------------------------------------------

function applyState(m) {
  state = m;
  const main = $("views");
  m.views.forEach((v, i) => {
    let view = views[i];
    if (!view || view.W !== v.width || view.H !== v.height) {
      let canvas = i === 0 ? $("view") : $(`view${i}`);
      if (!canvas) {
        const fig = document.createElement("figure");
        canvas = document.createElement("canvas");
        canvas.id = `view${i}`;
        const cap = document.createElement("figcaption");
        cap.textContent = v.label;
        fig.append(canvas, cap);
        main.append(fig);
      }
      canvas.width = v.width;
      canvas.height = v.height;
      const ctx = canvas.getContext("2d");
      view = { canvas, ctx, W: v.width, H: v.height, Y: new Float64Array(v.width * v.height),
               S: new Float64Array(v.width * v.height).fill(NaN),
               image: ctx.createImageData(v.width, v.height) };
      views[i] = view;
    }
    view.shaded = v.shaded;
  });
  $("undo").disabled = !m.undo;
  $("redo").disabled = !m.redo;
  if (document.activeElement !== $("iso")) $("iso").value = m.iso ?? "";
  if (document.activeElement !== $("sigma")) $("sigma").value = m.sigma;
  if (state.blend !== undefined && blendUnset) { blend = state.blend; blendUnset = false; }
  $("blend").value = blend;
}
let blendUnset = true;

function currentBlend() {
  return mode === "shaded" ? 1.0 : mode === "transparent" ? 0.0 : blend;
}

function paint(buf) {
  const h = new DataView(buf, 0, HEADER);
  const flags = h.getUint8(1), vi = h.getUint16(2, true);
  const x0 = h.getInt32(4, true), y0 = h.getInt32(8, true);
  const x1 = h.getInt32(12, true), y1 = h.getInt32(16, true);
  const W = h.getInt32(20, true), H = h.getInt32(24, true);
  const w = x1 - x0, hh = y1 - y0, n = w * hh;
  const view = views[vi];
  if (!view) return;
  if (flags & FLAG_COLOR) { // emission and absorption: R, G, B a pixel
    const rgb = new Float64Array(buf, HEADER, 3 * n);
    colourRGB(view.image.data, view.W, rgb, x0, y0, w, hh);
    view.ctx.putImageData(view.image, 0, 0, x0, y0, w, hh);
    frames++;
    recentFrames.push(performance.now());
    return;
  }
  const Y = new Float64Array(buf, HEADER, n);
  const S = flags & FLAG_SHADE ? new Float64Array(buf, HEADER + 8 * n, n) : null;
  if (flags & FLAG_PREVIEW) { // a low-resolution frame of the view being turned
    const off = new OffscreenCanvas(W, H);
    const octx = off.getContext("2d");
    const img = octx.createImageData(W, H);
    colourRect(img.data, W, Y, S || Y, 0, 0, W, H, !!S, currentBlend(), state.color);
    octx.putImageData(img, 0, 0);
    view.ctx.imageSmoothingEnabled = true;
    view.ctx.drawImage(off, 0, 0, view.W, view.H);
    previews++;
  } else {
    for (let r = 0; r < hh; r++) { // into the view's planes
      view.Y.set(Y.subarray(r * w, (r + 1) * w), (y0 + r) * view.W + x0);
      if (S) view.S.set(S.subarray(r * w, (r + 1) * w), (y0 + r) * view.W + x0);
    }
    view.shaded = !!S;
    colourRect(view.image.data, view.W, view.Y, view.S, x0, y0, w, hh, view.shaded,
               currentBlend(), state.color);
    view.ctx.putImageData(view.image, 0, 0, x0, y0, w, hh);
  }
  frames++;
  recentFrames.push(performance.now());
}

function repaintAll() {
  if (state && state.colored) return; // a coloured view has no blend to change
  for (const v of views) {
    if (!v) continue;
    colourRect(v.image.data, v.W, v.Y, v.S, 0, 0, v.W, v.H, v.shaded, currentBlend(),
               state.color);
    v.ctx.putImageData(v.image, 0, 0);
  }
}

// -- strokes ----------------------------------------------------------------

let stroke = null; // {busy, next: [x, y, t] or null, ended, done: promise}

function brushParams() {
  return { op: $("op").value, radius: Number($("radius").value),
           amount: Number($("amount").value) };
}

function strokeDown(x, y, t) {
  const p = brushParams();
  const pick = mode === "transparent" || !state.views[0].shaded ? "densest" : "surface";
  const s = { busy: false, next: null, ended: false, idle: [] };
  stroke = s;
  s.begun = request({ type: "stroke_begin", op: p.op, radius: p.radius, amount: p.amount,
                     pick });
  strokeMove(x, y, t);
}

// A stamp at (x, y), the pointer event's time t; while one is in flight,
// the newest position waits (the stroke follows the pointer, never queues).
function strokeMove(x, y, t) {
  const s = stroke;
  if (!s) return;
  s.next = [x, y, t];
  if (!s.busy) pump(s);
}

async function pump(s) {
  s.busy = true;
  try {
    await s.begun;
    while (s.next) {
      const [x, y, t] = s.next;
      s.next = null;
      const r = await request({ type: "stamp", x, y });
      if (r.applied) latencies.push(performance.now() - t);
    }
  } catch (e) {
    say(`stroke: ${e.message}`, true);
  } finally {
    s.busy = false;
    s.idle.splice(0).forEach((f) => f());
  }
}

function whenIdle(s) {
  return s.busy ? new Promise((r) => s.idle.push(r)) : Promise.resolve();
}

async function strokeUp() {
  const s = stroke;
  if (!s || s.ended) return null;
  s.ended = true;
  await whenIdle(s);
  await s.begun.catch(() => null);
  stroke = null;
  const r = await request({ type: "stroke_end" });
  lastStroke = r.stamps;
  return r.stamps;
}
let lastStroke = [];

// -- orbit, pan, zoom -------------------------------------------------------

let turn = null;  // {yaw, pitch, pan, zoom} accumulated since the last request
let inflight = 0; // turn requests on their way: two, so that the server
                  // renders the next preview while this one travels and paints
let turning = false;
const MAX_INFLIGHT = 2;

function turnBy(d) {
  turn = turn || { yaw: 0, pitch: 0, pan: [0, 0], zoom: 1 };
  turn.yaw += d.yaw || 0;
  turn.pitch += d.pitch || 0;
  turn.pan[0] += (d.pan || [0, 0])[0];
  turn.pan[1] += (d.pan || [0, 0])[1];
  turn.zoom *= d.zoom || 1;
  turnPump();
}

function turnPump() {
  while (turn && inflight < MAX_INFLIGHT) {
    const t = turn;
    turn = null;
    t.yaw = Math.max(-360, Math.min(360, t.yaw));
    t.pitch = Math.max(-360, Math.min(360, t.pitch));
    t.zoom = Math.max(1e-3, Math.min(1e3, t.zoom));
    inflight++;
    turning = true;
    request({ type: "turn", ...t, surface: mode !== "transparent" && $("preview").value === "surface" })
      .catch((e) => say(`turn: ${e.message}`, true))
      .finally(() => {
        inflight--;
        turning = inflight > 0;
        turnPump();
      });
  }
}

// (settling counts the settles not yet answered, so that idle() waits for
// one that is still waiting for the turn's last preview)
let settling = 0;
async function settle() {
  settling++;
  try {
    while (turning || turn) await new Promise((r) => setTimeout(r, 5));
    say("rebuilding the session for the new view…");
    await request({ type: "settle" });
    say("");
  } finally {
    settling--;
  }
}

// -- the mouse --------------------------------------------------------------

function canvasXY(ev) {
  const c = $("view"), r = c.getBoundingClientRect();
  return [(ev.clientX - r.left) * c.width / r.width, (ev.clientY - r.top) * c.height / r.height];
}

const tool = () => document.querySelector("input[name=tool]:checked").value;
let drag = null;

$("view").addEventListener("pointerdown", (ev) => {
  ev.preventDefault();
  $("view").setPointerCapture(ev.pointerId);
  const [x, y] = canvasXY(ev);
  if (tool() === "sculpt" && ev.button === 0 && !ev.shiftKey) {
    strokeDown(x, y, ev.timeStamp);
    drag = { kind: "stroke" };
  } else {
    drag = { kind: ev.button === 2 || ev.shiftKey ? "pan" : "orbit", x: ev.clientX,
             y: ev.clientY, moved: false };
  }
});
$("view").addEventListener("pointermove", (ev) => {
  if (!drag) return;
  if (drag.kind === "stroke") {
    const [x, y] = canvasXY(ev);
    strokeMove(x, y, ev.timeStamp);
    return;
  }
  const dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
  drag.x = ev.clientX;
  drag.y = ev.clientY;
  if (!dx && !dy) return;
  drag.moved = true;
  if (drag.kind === "orbit") turnBy({ yaw: dx * DEG_PER_PIXEL, pitch: dy * DEG_PER_PIXEL });
  else turnBy({ pan: [dx, dy] });
});
function pointerEnd() {
  const d = drag;
  drag = null;
  if (!d) return;
  if (d.kind === "stroke") strokeUp();
  else if (d.moved) settle();
}
$("view").addEventListener("pointerup", pointerEnd);
$("view").addEventListener("pointercancel", pointerEnd);
$("view").addEventListener("contextmenu", (ev) => ev.preventDefault());
let wheelTimer = null;
$("view").addEventListener("wheel", (ev) => {
  ev.preventDefault();
  turnBy({ zoom: Math.exp(-ev.deltaY * 0.002) });
  clearTimeout(wheelTimer);
  wheelTimer = setTimeout(settle, 250);
}, { passive: false });

// -- controls ---------------------------------------------------------------

$("mode").addEventListener("change", () => { mode = $("mode").value; repaintAll(); });
$("blend").addEventListener("input", () => { blend = Number($("blend").value); repaintAll(); });
$("iso").addEventListener("change", () => {
  const v = $("iso").value.trim();
  request({ type: "set_iso", iso: v === "" ? null : Number(v) }).catch(() => null);
});
$("sigma").addEventListener("change", () => {
  request({ type: "set_sigma", sigma: Number($("sigma").value) }).catch(() => null);
});
$("undo").addEventListener("click", () => request({ type: "undo" }).catch(() => null));
$("redo").addEventListener("click", () => request({ type: "redo" }).catch(() => null));
$("save").addEventListener("click", async () => {
  const r = await request({ type: "save" });
  say(`saved ${r.path}`);
});
$("png").addEventListener("click", () => {
  $("view").toBlob((blob) => {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = "splinecast-view.png";
    a.click();
    URL.revokeObjectURL(a.href);
  }, "image/png");
});

function quantile(xs, q) {
  if (!xs.length) return null;
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))];
}

setInterval(() => {
  const now = performance.now();
  recentFrames = recentFrames.filter((t) => now - t < 1000);
  const p50 = quantile(latencies, 0.5), p99 = quantile(latencies, 0.99);
  $("stats").textContent = `${recentFrames.length} fps · edit-to-paint ` +
    (p50 === null ? "–" : `p50 ${p50.toFixed(1)} ms, p99 ${p99.toFixed(1)} ms`) +
    ` · ${frames} frames`;
}, 250);

// -- the automation surface -------------------------------------------------

window.splinecastViewer = {
  ready: () => readyPromise,
  stats: () => ({ frames, p50_latency_ms: quantile(latencies, 0.5),
                  p99_latency_ms: quantile(latencies, 0.99), stamps: latencies.length }),
  // A stroke through canvas pixel points, by the handlers the mouse uses;
  // resolves to the stamps the server applied ({op, center, radius, amount}).
  async stroke(op, points, radius, amount) {
    $("op").value = op;
    $("radius").value = radius;
    $("amount").value = amount;
    const [x0, y0] = points[0];
    strokeDown(x0, y0, performance.now());
    for (const [x, y] of points.slice(1)) {
      await whenIdle(stroke);
      strokeMove(x, y, performance.now());
    }
    return strokeUp();
  },
  // A turn as the mouse makes one (degrees, pixels, factor); settle() ends it.
  async turn(yaw, pitch, pan = [0, 0], zoom = 1) {
    turnBy({ yaw, pitch, pan, zoom });
    while (turning || turn) await new Promise((r) => setTimeout(r, 2));
  },
  // A drag as the mouse makes one: a turn every `every` ms for `ms` ms
  // (not waiting for frames); resolves to the previews painted a second.
  async drag(yawPerStep, pitchPerStep, ms, every = 16) {
    const f0 = previews, t0 = performance.now();
    while (performance.now() - t0 < ms) {
      turnBy({ yaw: yawPerStep, pitch: pitchPerStep });
      await new Promise((r) => setTimeout(r, every));
    }
    while (turning || turn) await new Promise((r) => setTimeout(r, 2));
    const fps = (previews - f0) / ((performance.now() - t0) / 1e3);
    await settle();
    return fps;
  },
  settle,
  undo: () => request({ type: "undo" }),
  redo: () => request({ type: "redo" }),
  save: () => request({ type: "save" }),
  setMode(m) { mode = m; $("mode").value = m; repaintAll(); },
  // Resolves once no request is in flight and no turn or stroke is going on.
  async idle() {
    while (pending.size || turning || turn || stroke || settling) {
      await new Promise((r) => setTimeout(r, 5));
    }
  },
  state: () => state,
  lastStroke: () => lastStroke,
  resetStats() { latencies.length = 0; frames = 0; },
};
