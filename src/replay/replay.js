// swarm replay: draws one tracked run from the inlined, packed track (see src/replay/pack.rs).
// Layout contract the browser test relies on: the canvas sits at the page's top-left corner;
// a point (x, y) in metres is drawn at pixel (PAD + x * scale, PAD + (H - y) * scale) with
// scale = (SIZE - 2 PAD) / max(W, H); `#frame=K` opens the page paused at frame K by
// moving the slider. A field's cell (i, j) of level L > 0 covers [i w, (i+1) w) x
// [j h, (j+1) h) of the arena in its colour at opacity field_alpha[0] + field_alpha[1] L / 255.
"use strict";
const META = JSON.parse(document.getElementById("meta").textContent);
const SIZE = META.canvas, PAD = META.pad;
const W = META.scene.width, H = META.scene.height;
const SCALE = (SIZE - 2 * PAD) / Math.max(W, H);
const F = META.times.length, N = META.robots;
const canvas = document.getElementById("arena");
const ctx = canvas.getContext("2d");
const slider = document.getElementById("slider");
const play = document.getElementById("play");
const speed = document.getElementById("speed");
let X, Y, HD, ST, LD, FL = [], frame = 0, playing = false, last = null;

function px(x) { return PAD + x * SCALE; }
function py(y) { return PAD + (H - y) * SCALE; }

async function inflate(id) {
  const bytes = Uint8Array.from(atob(document.getElementById(id).textContent.trim()), c => c.charCodeAt(0));
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  return new Response(stream).arrayBuffer();
}

async function unpack() {
  const buf = await inflate("track");
  // The fields' levels: each layer's frames one after the other.
  const fbuf = await inflate("fields");
  let at = 0;
  for (const f of META.fields) {
    const n = F * f.columns * f.rows;
    FL.push(new Uint8Array(fbuf, at, n)); at += n;
  }
  const n = F * N;
  const dx = new Int16Array(buf, 0, n), dy = new Int16Array(buf, 2 * n, n);
  HD = new Uint8Array(buf, 4 * n, n); ST = new Uint8Array(buf, 5 * n, n); LD = new Uint8Array(buf, 6 * n, n);
  X = new Float32Array(n); Y = new Float32Array(n);
  for (let r = 0; r < N; r++) {
    let qx = 0, qy = 0;
    for (let f = 0; f < F; f++) {
      const k = f * N + r;
      qx += dx[k]; qy += dy[k];
      X[k] = qx * META.quantum; Y[k] = qy * META.quantum;
    }
  }
}

// A disc is filled with its state's colour; a lit LED shows as a ring in its colour.
function ledOf(k) {
  return META.leds[LD[k]] === "off" ? null : META.led_colours[LD[k]];
}

function drawScene() {
  ctx.fillStyle = "#eeeeee"; ctx.fillRect(0, 0, SIZE, SIZE);
  ctx.fillStyle = "#ffffff"; ctx.fillRect(px(0), py(H), W * SCALE, H * SCALE);
  ctx.strokeStyle = "#000000"; ctx.lineWidth = 2; ctx.strokeRect(px(0), py(H), W * SCALE, H * SCALE);
  for (const s of META.scene.sites) {
    ctx.fillStyle = "#dfe8f3"; ctx.strokeStyle = "#7d9bc1"; ctx.lineWidth = 1;
    ctx.beginPath();
    if (s.half) ctx.rect(px(s.x - s.half[0]), py(s.y + s.half[1]), 2 * s.half[0] * SCALE, 2 * s.half[1] * SCALE);
    else ctx.arc(px(s.x), py(s.y), s.radius * SCALE, 0, 2 * Math.PI);
    ctx.fill(); ctx.stroke();
    ctx.fillStyle = "#36506f"; ctx.font = "12px sans-serif"; ctx.textAlign = "center";
    const label = s.name + " q=" + (+s.quality.toFixed(3));
    ctx.fillText(label, px(s.x), py(s.y) - (s.half ? s.half[1] : s.radius) * SCALE - 4);
  }
  ctx.strokeStyle = "#000000"; ctx.lineWidth = 3;
  for (const w of META.scene.walls) {
    ctx.beginPath(); ctx.moveTo(px(w[0]), py(w[1])); ctx.lineTo(px(w[2]), py(w[3])); ctx.stroke();
  }
}

// Each field's cells over the arena, under the robots: its colour, more opaque the higher
// the cell (levels of the run's largest value).
function drawFields() {
  const [a0, a1] = META.field_alpha;
  META.fields.forEach((f, k) => {
    const cells = f.columns * f.rows, base = frame * cells;
    ctx.fillStyle = f.colour;
    for (let c = 0; c < cells; c++) {
      const level = FL[k][base + c];
      if (level === 0) continue;
      const i = c % f.columns, j = Math.floor(c / f.columns);
      const x0 = i * f.cell_width, y1 = Math.min(H, (j + 1) * f.cell_height);
      const w = Math.min(W - x0, f.cell_width), h = y1 - j * f.cell_height;
      if (w <= 0 || h <= 0) continue;
      ctx.globalAlpha = a0 + a1 * level / 255;
      ctx.fillRect(px(x0), py(y1), w * SCALE, h * SCALE);
    }
    ctx.globalAlpha = 1;
  });
}

function fieldLegend() {
  const rows = META.fields.map(f => "<tr><td><span class=sw style='background:" + f.colour + "'></span>" + f.name + "</td><td>up to " + (+f.max.toPrecision(3)) + "</td></tr>");
  document.getElementById("field-legend").innerHTML = rows.join("");
}

function draw() {
  drawScene();
  drawFields();
  const radius = Math.max(3, META.scene.body_radius * SCALE || 4);
  const counts = new Array(META.states.length).fill(0);
  for (let r = 0; r < N; r++) {
    const k = frame * N + r, x = px(X[k]), y = py(Y[k]);
    counts[ST[k]]++;
    ctx.fillStyle = META.state_colours[ST[k]];
    ctx.beginPath(); ctx.arc(x, y, radius, 0, 2 * Math.PI); ctx.fill();
    const led = ledOf(k);
    ctx.strokeStyle = led || "#222222"; ctx.lineWidth = led ? 3 : 1; ctx.stroke();
    // The heading: a dot near the rim (the disc's centre keeps its colour).
    const a = HD[k] / 256 * 2 * Math.PI;
    ctx.fillStyle = "#222222"; ctx.beginPath();
    ctx.arc(x + 0.65 * radius * Math.cos(a), y - 0.65 * radius * Math.sin(a), Math.max(1, radius / 5), 0, 2 * Math.PI);
    ctx.fill();
  }
  document.getElementById("time").textContent = "t = " + META.times[frame] + " " + META.time_unit + "  (frame " + (frame + 1) + " of " + F + ")";
  const rows = META.states.map((s, i) => "<tr><td><span class=sw style='background:" + META.state_colours[i] + "'></span>" + s + "</td><td>" + counts[i] + "</td></tr>");
  document.getElementById("counts").innerHTML = rows.join("");
  slider.value = frame;
}

function tick(now) {
  if (!playing) return;
  if (last !== null) {
    const advance = (now - last) / 1000 * Number(speed.value);
    const target = META.times[frame] + advance;
    while (frame < F - 1 && META.times[frame + 1] <= target) frame++;
    if (frame === F - 1) { playing = false; play.textContent = "play"; }
  }
  last = now; draw();
  requestAnimationFrame(tick);
}

play.onclick = () => {
  playing = !playing; play.textContent = playing ? "pause" : "play"; last = null;
  if (playing) { if (frame === F - 1) frame = 0; requestAnimationFrame(tick); }
};
slider.max = F - 1;
slider.addEventListener("input", () => { frame = Number(slider.value); draw(); });

function fromHash() {
  const m = /frame=(\d+)/.exec(location.hash);
  if (m) { slider.value = Math.min(F - 1, Number(m[1])); slider.dispatchEvent(new Event("input")); }
}

unpack().then(() => {
  fieldLegend(); draw(); fromHash(); window.addEventListener("hashchange", fromHash);
  document.body.dataset.ready = "1";
});
