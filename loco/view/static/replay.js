// mp-ompl replay page: draws replay.json (see loco/view/record.py) with hand-written WebGL
// (the scene) and 2D canvas (timeline, S margins). No third-party code: it works offline.
"use strict";

const COLOURS = {
  lie: "#9467bd", stand: "#1f77b4", walk: "#2ca02c", land: "#ff7f0e", roll: "#d62728",
  damping: "#999999",
};
const TRIGGER_COLOURS = { start: "#555", tube: "#d62728", periodic: "#1f77b4" };
const state = { ready: false, frame: 0, error: null, renders: 0 };
window.replayState = state;

// ---------------------------------------------------------------- small linear algebra
function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
  return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
}
function lookAt(eye, target, up) {
  let zx = eye[0] - target[0], zy = eye[1] - target[1], zz = eye[2] - target[2];
  let l = Math.hypot(zx, zy, zz); zx /= l; zy /= l; zz /= l;
  let xx = up[1] * zz - up[2] * zy, xy = up[2] * zx - up[0] * zz, xz = up[0] * zy - up[1] * zx;
  l = Math.hypot(xx, xy, xz); xx /= l; xy /= l; xz /= l;
  const yx = zy * xz - zz * xy, yy = zz * xx - zx * xz, yz = zx * xy - zy * xx;
  return [xx, yx, zx, 0, xy, yy, zy, 0, xz, yz, zz, 0,
    -(xx * eye[0] + xy * eye[1] + xz * eye[2]), -(yx * eye[0] + yy * eye[1] + yz * eye[2]),
    -(zx * eye[0] + zy * eye[1] + zz * eye[2]), 1];
}
function mul(a, b) { // column-major 4x4: a * b
  const o = new Array(16);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
    o[c * 4 + r] = a[r] * b[c * 4] + a[4 + r] * b[c * 4 + 1] + a[8 + r] * b[c * 4 + 2] + a[12 + r] * b[c * 4 + 3];
  }
  return o;
}
// Model matrix from a position p (3), a row-major rotation R (9) and per-axis scale s (3);
// normal matrix R S^-1 (column-major 3x3).
function model(p, R, s) {
  return {
    m: [R[0] * s[0], R[3] * s[0], R[6] * s[0], 0, R[1] * s[1], R[4] * s[1], R[7] * s[1], 0,
      R[2] * s[2], R[5] * s[2], R[8] * s[2], 0, p[0], p[1], p[2], 1],
    n: [R[0] / s[0], R[3] / s[0], R[6] / s[0], R[1] / s[1], R[4] / s[1], R[7] / s[1],
      R[2] / s[2], R[5] / s[2], R[8] / s[2]],
  };
}
// Rotation (row-major) taking z to the unit vector d.
function rotZTo(d) {
  const z = d, a = Math.abs(z[2]) < 0.9 ? [0, 0, 1] : [1, 0, 0];
  let x = [a[1] * z[2] - a[2] * z[1], a[2] * z[0] - a[0] * z[2], a[0] * z[1] - a[1] * z[0]];
  const l = Math.hypot(...x); x = x.map((v) => v / l);
  const y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]];
  return [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]];
}
const IDENT = [1, 0, 0, 0, 1, 0, 0, 0, 1];

// ---------------------------------------------------------------- meshes
function boxMesh() {
  const p = [], n = [];
  const faces = [[0, 1], [0, -1], [1, 1], [1, -1], [2, 1], [2, -1]];
  for (const [ax, sg] of faces) {
    const u = (ax + 1) % 3, v = (ax + 2) % 3;
    const quad = [[-1, -1], [1, -1], [1, 1], [-1, -1], [1, 1], [-1, 1]];
    for (const [a, b] of quad) {
      const q = [0, 0, 0]; q[ax] = sg; q[u] = sg > 0 ? a : b; q[v] = sg > 0 ? b : a;
      const nn = [0, 0, 0]; nn[ax] = sg;
      p.push(...q); n.push(...nn);
    }
  }
  return { p, n };
}
function sphereMesh(nu, nv) {
  const p = [], n = [];
  const pt = (i, j) => {
    const th = Math.PI * i / nv, ph = 2 * Math.PI * j / nu;
    return [Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th)];
  };
  for (let i = 0; i < nv; i++) for (let j = 0; j < nu; j++) {
    const a = pt(i, j), b = pt(i + 1, j), c = pt(i + 1, j + 1), d = pt(i, j + 1);
    for (const q of [a, b, c, a, c, d]) { p.push(...q); n.push(...q); }
  }
  return { p, n };
}
function cylinderMesh(nu) {
  const p = [], n = [];
  for (let j = 0; j < nu; j++) {
    const a0 = 2 * Math.PI * j / nu, a1 = 2 * Math.PI * (j + 1) / nu;
    const c0 = Math.cos(a0), s0 = Math.sin(a0), c1 = Math.cos(a1), s1 = Math.sin(a1);
    const side = [[c0, s0, -1], [c1, s1, -1], [c1, s1, 1], [c0, s0, -1], [c1, s1, 1], [c0, s0, 1]];
    for (const q of side) { p.push(...q); n.push(q[0], q[1], 0); }
    for (const z of [-1, 1]) {
      const tri = z > 0 ? [[0, 0, z], [c0, s0, z], [c1, s1, z]] : [[0, 0, z], [c1, s1, z], [c0, s0, z]];
      for (const q of tri) { p.push(...q); n.push(0, 0, z); }
    }
  }
  return { p, n };
}

// ---------------------------------------------------------------- WebGL scene
const VS = `attribute vec3 aPos; attribute vec3 aNormal;
uniform mat4 uMvp; uniform mat4 uModel; uniform mat3 uNormal;
varying vec3 vN; varying vec3 vW;
void main() { vN = uNormal * aNormal; vec4 w = uModel * vec4(aPos, 1.0); vW = w.xyz; gl_Position = uMvp * w; }`;
const FS = `precision mediump float; uniform vec4 uColor; uniform float uLit; varying vec3 vN; varying vec3 vW;
void main() { vec3 n = normalize(vN); vec3 l = normalize(vec3(0.4, 0.3, 0.85));
  float d = mix(1.0, 0.35 + 0.65 * abs(dot(n, l)), uLit); gl_FragColor = vec4(uColor.rgb * d, uColor.a); }`;

class Scene {
  constructor(canvas) {
    const gl = canvas.getContext("webgl", { antialias: false, preserveDrawingBuffer: false });
    if (!gl) throw new Error("WebGL is not available in this browser");
    this.gl = gl; this.canvas = canvas;
    const prog = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, VS], [gl.FRAGMENT_SHADER, FS]]) {
      const s = gl.createShader(type); gl.shaderSource(s, src); gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      gl.attachShader(prog, s);
    }
    gl.linkProgram(prog); gl.useProgram(prog);
    this.loc = {
      pos: gl.getAttribLocation(prog, "aPos"), normal: gl.getAttribLocation(prog, "aNormal"),
      mvp: gl.getUniformLocation(prog, "uMvp"), model: gl.getUniformLocation(prog, "uModel"),
      nmat: gl.getUniformLocation(prog, "uNormal"), color: gl.getUniformLocation(prog, "uColor"),
      lit: gl.getUniformLocation(prog, "uLit"),
    };
    this.meshes = { box: this.upload(boxMesh()), sphere: this.upload(sphereMesh(16, 10)), cylinder: this.upload(cylinderMesh(18)) };
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND); gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    this.cam = { az: -2.2, el: 0.45, dist: 1.6 };
    this.installMouse();
  }
  upload(mesh) {
    const gl = this.gl;
    const pb = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, pb); gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(mesh.p), gl.STATIC_DRAW);
    const nb = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, nb); gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(mesh.n), gl.STATIC_DRAW);
    return { pb, nb, count: mesh.p.length / 3, mode: gl.TRIANGLES };
  }
  lines(points) { // LINE_STRIP buffer of points [[x,y,z],...]
    const flat = new Float32Array(points.length * 3);
    points.forEach((q, i) => flat.set(q, 3 * i));
    const gl = this.gl;
    const pb = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, pb); gl.bufferData(gl.ARRAY_BUFFER, flat, gl.STATIC_DRAW);
    const nb = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, nb); gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(flat.length), gl.STATIC_DRAW);
    return { pb, nb, count: points.length, mode: gl.LINE_STRIP };
  }
  installMouse() {
    let drag = null;
    this.canvas.addEventListener("mousedown", (e) => { drag = [e.clientX, e.clientY]; });
    window.addEventListener("mouseup", () => { drag = null; });
    window.addEventListener("mousemove", (e) => {
      if (!drag) return;
      this.cam.az -= (e.clientX - drag[0]) * 0.01;
      this.cam.el = Math.max(-0.1, Math.min(1.5, this.cam.el + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY]; requestRender();
    });
    this.canvas.addEventListener("wheel", (e) => {
      e.preventDefault(); this.cam.dist = Math.max(0.3, Math.min(8, this.cam.dist * Math.exp(e.deltaY * 0.001))); requestRender();
    }, { passive: false });
  }
  begin(target) {
    const gl = this.gl, c = this.cam;
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(0.875, 0.902, 0.933, 1); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const eye = [target[0] + c.dist * Math.cos(c.el) * Math.cos(c.az), target[1] + c.dist * Math.cos(c.el) * Math.sin(c.az), target[2] + c.dist * Math.sin(c.el)];
    this.vp = mul(perspective(0.8, this.canvas.width / this.canvas.height, 0.02, 60), lookAt(eye, target, [0, 0, 1]));
  }
  draw(mesh, mm, rgba, lit = 1) {
    const gl = this.gl, L = this.loc;
    gl.bindBuffer(gl.ARRAY_BUFFER, mesh.pb); gl.enableVertexAttribArray(L.pos); gl.vertexAttribPointer(L.pos, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, mesh.nb); gl.enableVertexAttribArray(L.normal); gl.vertexAttribPointer(L.normal, 3, gl.FLOAT, false, 0, 0);
    gl.uniformMatrix4fv(L.mvp, false, this.vp); gl.uniformMatrix4fv(L.model, false, mm.m);
    gl.uniformMatrix3fv(L.nmat, false, mm.n); gl.uniform4fv(L.color, rgba); gl.uniform1f(L.lit, lit);
    gl.drawArrays(mesh.mode, 0, mesh.count);
  }
  geom(g, p, R, rgba) { // a MuJoCo geom: type, size (MuJoCo's meaning), world pose
    const s = g.size, M = this.meshes;
    switch (g.type) {
      case "box": this.draw(M.box, model(p, R, s), rgba); break;
      case "sphere": this.draw(M.sphere, model(p, R, [s[0], s[0], s[0]]), rgba); break;
      case "ellipsoid": this.draw(M.sphere, model(p, R, s), rgba); break;
      case "cylinder": this.draw(M.cylinder, model(p, R, [s[0], s[0], s[1]]), rgba); break;
      case "capsule": {
        this.draw(M.cylinder, model(p, R, [s[0], s[0], s[1]]), rgba);
        for (const sg of [-1, 1]) {
          const c = [p[0] + sg * s[1] * R[2], p[1] + sg * s[1] * R[5], p[2] + sg * s[1] * R[8]];
          this.draw(M.sphere, model(c, R, [s[0], s[0], s[0]]), rgba);
        }
        break;
      }
      case "plane": {
        const hx = s[0] > 0 ? s[0] : 10, hy = s[1] > 0 ? s[1] : 10;
        this.draw(M.box, model([p[0], p[1], p[2] - 0.001], R, [hx, hy, 0.001]), rgba);
        break;
      }
      default: break;
    }
  }
  arrow(tip, vec, rgba) { // an arrow ending at tip, along vec (m)
    const len = Math.hypot(...vec);
    if (len < 1e-6) return;
    const d = vec.map((v) => v / len), R = rotZTo(d);
    const mid = tip.map((v, i) => v - d[i] * len / 2);
    const gl = this.gl;
    gl.disable(gl.DEPTH_TEST); // drawn over the robot: the point of action is often inside it
    this.draw(this.meshes.cylinder, model(mid, R, [0.012, 0.012, len / 2]), rgba);
    this.draw(this.meshes.cylinder, model(tip.map((v, i) => v - d[i] * 0.03), R, [0.03, 0.03, 0.03]), rgba);
    const tail = tip.map((v, i) => v - d[i] * len);
    this.draw(this.meshes.sphere, model(tail, IDENT, [0.015, 0.015, 0.015]), rgba);
    gl.enable(gl.DEPTH_TEST);
  }
}

// ---------------------------------------------------------------- data helpers
let R = null, scene = null, grid = null, pathLine = null, tlBase = null, mgBase = null;
const el = (id) => document.getElementById(id);
function fmt(v, d = 3) { return v === null || v === undefined ? "–" : (typeof v === "number" ? v.toFixed(d) : String(v)); }
function lastAtOrBefore(list, t, key = "t_s") { // index of the last item with item[key] <= t, -1 if none
  let lo = 0, hi = list.length - 1, ans = -1;
  while (lo <= hi) { const m = (lo + hi) >> 1; if (list[m][key] <= t + 1e-9) { ans = m; lo = m + 1; } else hi = m - 1; }
  return ans;
}
function activeAt(t) { const i = lastAtOrBefore(R.timeline, t, "t0_s"); return i < 0 ? "damping" : R.timeline[i].primitive; }
function rgbaOf(c, a = 1) { return [c[0], c[1], c[2], a]; }

// ---------------------------------------------------------------- charts
const PAD_L = 92, PAD_R = 12;
function tx(canvas, t) { const T = R.frames.t_s[R.frames.t_s.length - 1] || 1; return PAD_L + (canvas.width - PAD_L - PAD_R) * t / T; }
function timeFromX(canvas, x) { const T = R.frames.t_s[R.frames.t_s.length - 1] || 1; return Math.max(0, Math.min(T, (x - PAD_L) / (canvas.width - PAD_L - PAD_R) * T)); }
function axis(ctx, canvas, y) {
  const T = R.frames.t_s[R.frames.t_s.length - 1];
  ctx.strokeStyle = "#999"; ctx.fillStyle = "#555"; ctx.font = "10px sans-serif"; ctx.beginPath();
  ctx.moveTo(PAD_L, y); ctx.lineTo(canvas.width - PAD_R, y); ctx.stroke();
  const step = T > 30 ? 5 : (T > 8 ? 1 : 0.5);
  for (let t = 0; t <= T + 1e-9; t += step) { const x = tx(canvas, t); ctx.fillText(t.toFixed(step < 1 ? 1 : 0), x - 4, y + 11); ctx.fillRect(x, y, 1, 3); }
}
function drawTimelineBase() {
  const c = el("timeline"), cv = document.createElement("canvas"); cv.width = c.width; cv.height = c.height;
  const ctx = cv.getContext("2d");
  ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, cv.width, cv.height);
  const rows = { active: 6, switch: 32, plan: 54, chain: 76, tube: 112, dist: 134 };
  ctx.font = "11px sans-serif"; ctx.fillStyle = "#333";
  const labels = [["active", "primitive"], ["switch", "switches"], ["plan", "plan requests"], ["chain", "planned chains"], ["tube", "tube dev/bound"], ["dist", "disturbance"]];
  for (const [k, text] of labels) ctx.fillText(text, 4, rows[k] + 13);
  for (const s of R.timeline) {
    ctx.fillStyle = COLOURS[s.primitive] || "#666"; const x0 = tx(cv, s.t0_s), x1 = tx(cv, s.t1_s);
    ctx.fillRect(x0, rows.active, Math.max(1, x1 - x0), 20);
    if (x1 - x0 > 30) { ctx.fillStyle = "#fff"; ctx.fillText(s.primitive, x0 + 3, rows.active + 14); }
  }
  for (const s of R.switches) {
    const x = tx(cv, s.t_s);
    ctx.fillStyle = s.certified === true ? "#1a7f37" : (s.certified === false ? "#c62828" : "#888");
    ctx.beginPath(); ctx.moveTo(x, rows.switch); ctx.lineTo(x - 5, rows.switch + 16); ctx.lineTo(x + 5, rows.switch + 16); ctx.fill();
  }
  for (const r of R.requests) {
    const x = tx(cv, r.t_s); ctx.fillStyle = TRIGGER_COLOURS[r.trigger] || "#8c564b"; ctx.fillRect(x - 1, rows.plan, 3, 16);
    const lat = r.replies.length && r.replies[0].latency_ms ? r.replies[0].latency_ms / 1000 : 0;
    ctx.fillRect(x, rows.plan + 7, Math.max(1, tx(cv, r.t_s + lat) - x), 3);
  }
  let lane = 0;
  for (const r of R.requests) for (const rep of r.replies) {
    if (rep.rejected || rep.stage !== "feasible" || !rep.primitives || !rep.primitives.length) continue;
    let t = rep.t_s; const y = rows.chain + 8 * (lane % 4); lane++;
    rep.primitives.forEach((p, i) => {
      const d = rep.dt_s[i] || 0; ctx.fillStyle = COLOURS[p] || "#666";
      ctx.fillRect(tx(cv, t), y, Math.max(2, tx(cv, t + d) - tx(cv, t)), 6); t += d;
    });
  }
  for (const tc of R.tube_checks) {
    const x = tx(cv, tc.t_s), ratio = Math.min(4, tc.deviation / tc.bound);
    ctx.fillStyle = "#d62728"; ctx.fillRect(x - 1, rows.tube + 18 - 4.5 * ratio, 3, 4.5 * ratio);
  }
  ctx.fillStyle = "#ccc"; ctx.fillRect(PAD_L, rows.tube + 18 - 4.5, cv.width - PAD_L - PAD_R, 1);
  for (const d of R.disturbances) {
    ctx.fillStyle = d.kind === "leg_pull" ? "#ff9800" : "#d32f2f"; const x0 = tx(cv, d.start_s);
    ctx.fillRect(x0 - 1, rows.dist, Math.max(3, tx(cv, d.end_s) - x0), 14);
  }
  axis(ctx, cv, cv.height - 14);
  tlBase = cv;
}
function marginScale(m) { return Math.asinh(m / 0.01) / Math.asinh(10 / 0.01); }
function drawMarginsBase() {
  const c = el("margins"), cv = document.createElement("canvas"); cv.width = c.width; cv.height = c.height;
  const ctx = cv.getContext("2d");
  ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, cv.width, cv.height);
  const top = 8, h = cv.height - 32, y0 = top + h / 2;
  const yOf = (m) => y0 - (h / 2) * Math.max(-1, Math.min(1, marginScale(m)));
  ctx.fillStyle = "#333"; ctx.font = "11px sans-serif";
  ctx.fillText("S margin", 4, top + 12); ctx.fillText("(asinh scale)", 4, top + 26);
  ctx.fillText("inside ↑", 4, y0 - 6); ctx.fillText("outside ↓", 4, y0 + 14);
  ctx.strokeStyle = "#444"; ctx.beginPath(); ctx.moveTo(PAD_L, y0); ctx.lineTo(cv.width - PAD_R, y0); ctx.stroke();
  let li = 0;
  for (const [name, s] of Object.entries(R.s_margins)) {
    ctx.strokeStyle = COLOURS[name] || "#666"; ctx.lineWidth = 1.3; ctx.beginPath();
    let pen = false;
    s.margin.forEach((m, i) => {
      if (m === null) { pen = false; return; }
      const x = tx(cv, R.frames.t_s[i]), y = yOf(m);
      if (pen) ctx.lineTo(x, y); else { ctx.moveTo(x, y); pen = true; }
    });
    ctx.stroke();
    ctx.fillStyle = COLOURS[name] || "#666"; const lx = PAD_L + 8 + li * 230;
    ctx.fillRect(lx, top, 10, 10); ctx.fillStyle = "#333";
    ctx.fillText(name + (s.args_known ? "" : " (no args known: not drawn)"), lx + 14, top + 9); li++;
  }
  ctx.lineWidth = 1;
  axis(ctx, cv, cv.height - 14);
  mgBase = cv;
}
// The charts are drawn once; the time cursor is an element moved over them (cheap to
// composite, where redrawing a chart per frame is not in a software-rendered browser).
function drawCursor(id, base, t) {
  const c = el(id);
  if (!c.dataset.drawn) {
    c.getContext("2d").drawImage(base, 0, 0); c.dataset.drawn = "1";
    c.dataset.ratio = c.getBoundingClientRect().width / c.width;
  }
  const x = tx(c, t) * parseFloat(c.dataset.ratio);
  el(id + "-cursor").style.transform = `translateX(${x.toFixed(1)}px)`;
}

// ---------------------------------------------------------------- tables
function fillTables() {
  const sw = el("switches").tBodies[0];
  R.switches.forEach((s, i) => {
    const tr = sw.insertRow(); tr.dataset.t = s.t_s; tr.id = "sw" + i;
    const cert = s.certified === null ? '<span class="unknown">unknown</span>' : (s.certified ? '<span class="in">yes</span>' : '<span class="out">no</span>');
    tr.innerHTML = `<td>${fmt(s.t_s)}</td><td>${s.previous} → <b style="color:${COLOURS[s.primitive] || "#000"}">${s.primitive}</b></td><td>${(s.args || []).map((a) => fmt(a, 2)).join(", ")}</td><td>${s.reason}</td><td>${cert}</td><td>${s.kind === null || s.kind === undefined ? '<span class="unknown">unknown</span>' : s.kind}</td>`;
  });
  const rq = el("requests").tBodies[0];
  R.requests.forEach((r, i) => {
    const tr = rq.insertRow(); tr.dataset.t = r.t_s; tr.id = "rq" + i;
    const reps = r.replies.map((p) => p.rejected ? `${p.stage}: rejected (${p.reason})`
      : `${p.stage}: ${p.status}, ${fmt(p.latency_ms, 0)} / ${fmt(p.compute_ms, 1)} ms${p.primitives && p.primitives.length ? ", " + p.primitives.join(" → ") : ""}`).join("<br>");
    tr.innerHTML = `<td>${r.id}</td><td>${fmt(r.t_s)}</td><td style="color:${TRIGGER_COLOURS[r.trigger] || "#8c564b"}">${r.trigger}</td><td>${r.deviation === null || r.deviation === undefined ? "" : fmt(r.deviation, 2) + " / " + fmt(r.bound, 2)}</td><td>${reps || "(no reply)"}</td>`;
  });
  const ds = el("disturbances").tBodies[0];
  for (const d of R.disturbances) {
    const tr = ds.insertRow(); tr.dataset.t = d.start_s;
    tr.innerHTML = `<td>${d.kind}</td><td>${fmt(d.start_s)}</td><td>${fmt(d.end_s)}</td><td>${d.force_world_n.map((v) => fmt(v, 0)).join(", ")}</td><td>${d.impulse_world_ns.map((v) => fmt(v, 2)).join(", ")}</td><td>${d.site || d.body}</td>`;
  }
  const ev = el("events").tBodies[0];
  for (const e of R.events) { const tr = ev.insertRow(); tr.dataset.t = e.t_s; tr.innerHTML = `<td>${fmt(e.t_s)}</td><td>${e.type}</td><td>${e.text}</td>`; }
  for (const l of R.lacks) { const li = document.createElement("li"); li.textContent = l; el("lacks").appendChild(li); }
  for (const tb of document.querySelectorAll("#tables tbody")) tb.addEventListener("click", (e) => {
    const tr = e.target.closest("tr"); if (tr && tr.dataset.t !== undefined) seekTime(parseFloat(tr.dataset.t));
  });
}
let curSw = -2, curRq = -2;
function markRow(prefix, idx, prev) {
  if (idx === prev) return idx;
  const old = el(prefix + prev); if (old) old.classList.remove("current");
  const now = el(prefix + idx); if (now) now.classList.add("current");
  return idx;
}

// ---------------------------------------------------------------- per-frame rendering
const FOOT_ORDER = ["FL", "FR", "RL", "RR"];
function render() {
  const t0 = performance.now();
  const f = state.frame, F = R.frames, t = F.t_s[f], base = F.base_pos_m[f];
  state.t = t;
  scene.begin(base);
  for (const g of R.scene.static) {
    if (g.type === "plane") { scene.geom(g, g.pos, g.mat, [0.8, 0.82, 0.8, 1]); continue; }
    scene.geom(g, g.pos, g.mat, rgbaOf(g.rgba));
  }
  scene.draw(grid, model([Math.round(base[0]), Math.round(base[1]), (R.scene.floor_z || 0) + 0.0005], IDENT, [1, 1, 1]), [0.55, 0.58, 0.6, 1], 0);
  const poses = F.geoms[f], contacts = F.contacts[f];
  R.scene.moving.forEach((g, i) => {
    const row = poses[i];
    let rgba = rgbaOf(g.rgba);
    const leg = FOOT_ORDER.indexOf(g.name.replace("_foot", ""));
    if (g.name.endsWith("_foot") && leg >= 0) rgba = contacts[leg] ? [0.1, 0.75, 0.2, 1] : [0.15, 0.15, 0.15, 1];
    if (F.fell[f] && g.name === "trunk") rgba = [0.85, 0.25, 0.25, 1];
    scene.geom(g, row.slice(0, 3), row.slice(3, 12), rgba);
  });
  scene.draw(pathLine, model([0, 0, 0], IDENT, [1, 1, 1]), [0.35, 0.35, 0.35, 1], 0);
  R.disturbances.forEach((d, j) => {
    if (t < d.start_s - 1e-9 || t > Math.max(d.end_s, d.start_s + R.hold_s)) return;
    const tip = F.disturbance_points_m[f][j], fn = Math.hypot(...d.force_world_n);
    const len = d.kind === "leg_pull" ? 0.15 + 0.35 * fn / 350 : 0.2 + 0.4 * Math.min(1, Math.hypot(...d.impulse_world_ns) / 20);
    const vec = d.force_world_n.map((v) => v / (fn || 1) * len);
    // A kick pushes: its arrow ends at the point of action; a pull drags: it starts there.
    const end = d.kind === "leg_pull" ? tip.map((v, i) => v + vec[i]) : tip;
    scene.arrow(end, vec, d.kind === "leg_pull" ? [1, 0.6, 0, 1] : [0.85, 0.1, 0.1, 1]);
  });
  drawCursor("timeline", tlBase, t);
  drawCursor("margins", mgBase, t);
  updateStatus(f, t);
  state.renders++; state.lastRenderMs = performance.now() - t0;
}
// The status tables are built once; each frame sets their cells' text (cheaper to lay out
// than rebuilding the tables).
const cells = {};
function buildStatus() {
  const now = el("now");
  for (const [key, label] of [["act", "active"], ["frame", "frame"], ["trunk", "trunk (m)"], ["ground", "ground est. (m)"], ["feet", "feet in contact"], ["dist", "disturbance"], ["fell", "fell"]]) {
    const tr = now.insertRow(); tr.insertCell().textContent = label; cells[key] = tr.insertCell();
  }
  cells.swatch = document.createElement("span"); cells.swatch.className = "swatch";
  cells.actName = document.createElement("b"); cells.act.append(cells.swatch, cells.actName);
  const mem = el("membership");
  for (const name of Object.keys(R.s_margins)) {
    const tr = mem.insertRow(), c0 = tr.insertCell();
    c0.innerHTML = `<span class="swatch" style="background:${COLOURS[name]}"></span>${name}`;
    const c1 = tr.insertCell(), word = document.createElement("span"), value = document.createTextNode("");
    c1.append(word, value); cells["m_" + name] = { word, value };
  }
}
function updateStatus(f, t) {
  const F = R.frames, act = activeAt(t);
  el("clock").textContent = `t = ${t.toFixed(3)} s`;
  el("slider").value = f;
  const dist = R.disturbances.filter((d) => t >= d.start_s - 1e-9 && t <= Math.max(d.end_s, d.start_s + R.hold_s));
  cells.swatch.style.background = COLOURS[act] || "#666"; cells.actName.textContent = act;
  cells.frame.textContent = `${f + 1} / ${F.t_s.length} (tick ${F.tick[f]})`;
  cells.trunk.textContent = F.base_pos_m[f].map((v) => v.toFixed(3)).join(", ");
  cells.ground.textContent = F.ground_z_m[f].toFixed(3);
  cells.feet.textContent = FOOT_ORDER.filter((_, i) => F.contacts[f][i]).join(" ") || "none";
  cells.dist.textContent = dist.length ? dist.map((d) => `${d.kind} ${Math.hypot(...d.force_world_n).toFixed(0)} N` + (t < d.end_s ? "" : ` (acted ${d.start_s.toFixed(3)}–${d.end_s.toFixed(3)} s)`)).join(", ") : (F.disturbance_n[f] > 0 ? F.disturbance_n[f].toFixed(0) + " N" : "none");
  cells.fell.textContent = F.fell[f] ? "yes" : "no"; cells.fell.className = F.fell[f] ? "out" : "";
  for (const [name, s] of Object.entries(R.s_margins)) {
    const m = s.margin[f], c = cells["m_" + name];
    if (m === null) { c.word.textContent = "no args known"; c.word.className = "unknown"; c.value.textContent = ""; continue; }
    c.word.textContent = s.inside[f] ? "inside" : "outside"; c.word.className = s.inside[f] ? "in" : "out";
    c.value.textContent = ` (${m.toPrecision(3)})`;
  }
  curSw = markRow("sw", lastAtOrBefore(R.switches, t), curSw);
  curRq = markRow("rq", lastAtOrBefore(R.requests, t), curRq);
}
let pending = false;
function requestRender() { if (!pending) { pending = true; requestAnimationFrame(() => { pending = false; render(); }); } }
// While the time moves (scrubbing, playing) the 3D view renders at half resolution: a
// software-rendered browser is fill-rate bound; it returns to full resolution once still.
const SCRUB_SCALE = 0.5, STILL_MS = 250;
let stillTimer = null;
function setScale(s) {
  const c = scene.canvas, w = Math.round(parseFloat(c.style.width) * s), h = Math.round(parseFloat(c.style.height) * s);
  if (c.width !== w) { c.width = w; c.height = h; }
}
function moving() {
  setScale(SCRUB_SCALE);
  clearTimeout(stillTimer);
  stillTimer = setTimeout(() => { if (!playing) { setScale(1); requestRender(); } }, STILL_MS);
}
function setFrame(i) { moving(); state.frame = Math.max(0, Math.min(R.frames.t_s.length - 1, i | 0)); state.t = R.frames.t_s[state.frame]; requestRender(); }
function frameAt(t) { // the last frame at or before t (the first if none)
  const T = R.frames.t_s; let lo = 0, hi = T.length - 1, ans = 0;
  while (lo <= hi) { const m = (lo + hi) >> 1; if (T[m] <= t + 1e-9) { ans = m; lo = m + 1; } else hi = m - 1; }
  return ans;
}
function seekTime(t) { setFrame(frameAt(t)); }

// ---------------------------------------------------------------- playback, test hooks
let playing = false, lastWall = 0, simT = 0;
function tick(now) {
  if (!playing) return;
  const speed = parseFloat(el("speed").value);
  simT += (now - lastWall) / 1000 * speed; lastWall = now;
  const T = R.frames.t_s;
  if (simT >= T[T.length - 1]) { simT = T[T.length - 1]; playing = false; el("play").textContent = "play"; }
  state.frame = frameAt(simT); moving(); render();
  requestAnimationFrame(tick);
}
function togglePlay() {
  playing = !playing; el("play").textContent = playing ? "pause" : "play";
  if (playing) { simT = R.frames.t_s[state.frame]; if (simT >= R.frames.t_s[R.frames.t_s.length - 1]) simT = 0; lastWall = performance.now(); requestAnimationFrame(tick); }
}
// Scrub through n frames, one per animation frame, the way dragging the slider does;
// resolves with the animation-frame rate (1/s) and the render time per frame (ms).
state.benchmarkScrub = (n = 150, stride = 3) => new Promise((resolve) => {
  const stamps = [], costs = []; let k = 0;
  function step(now) {
    stamps.push(now);
    state.frame = (state.frame + stride) % R.frames.t_s.length; moving(); render(); costs.push(state.lastRenderMs);
    if (++k < n) requestAnimationFrame(step);
    else {
      const span = (stamps[stamps.length - 1] - stamps[0]) / 1000;
      costs.sort((a, b) => a - b);
      resolve({ fps: (stamps.length - 1) / span, render_ms_median: costs[costs.length >> 1], render_ms_p95: costs[Math.floor(costs.length * 0.95)], frames: n });
    }
  }
  requestAnimationFrame(step);
});
// Jump to frame i and draw it at full resolution (tests, screenshots).
state.setFrame = (i) => { clearTimeout(stillTimer); setScale(1); state.frame = Math.max(0, Math.min(R.frames.t_s.length - 1, i | 0)); render(); return state.frame; };
state.setTime = (t) => state.setFrame(frameAt(t));
// Pixel statistics of the 3D canvas (for tests): distinct colours and a checksum.
state.sceneStats = () => {
  render(); // read in the same task as the draw: the drawing buffer is not preserved
  const gl = scene.gl, w = scene.canvas.width, h = scene.canvas.height, px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const colours = new Set(); let sum = 0;
  for (let i = 0; i < px.length; i += 4 * 7) { colours.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]); sum = (sum * 31 + px[i] + 3 * px[i + 1] + 7 * px[i + 2]) % 1000000007; }
  return { distinct: colours.size, checksum: sum, width: w, height: h };
};
// One video frame (PNG data URL): the 3D view at time t, full resolution, at w x h pixels,
// with the time, the active primitive and the disturbance burnt in.
let videoCanvas = null;
state.videoFrame = (t, w, h) => {
  const c = scene.canvas;
  if (parseFloat(c.style.width) !== w) { c.style.width = w + "px"; c.style.height = h + "px"; }
  state.setTime(t);
  if (!videoCanvas) { videoCanvas = document.createElement("canvas"); }
  videoCanvas.width = w; videoCanvas.height = h;
  const ctx = videoCanvas.getContext("2d");
  ctx.drawImage(c, 0, 0, w, h);
  const tt = R.frames.t_s[state.frame], act = activeAt(tt);
  const dist = R.disturbances.filter((d) => tt >= d.start_s - 1e-9 && tt <= Math.max(d.end_s, d.start_s + R.hold_s));
  ctx.fillStyle = "rgba(255,255,255,0.8)"; ctx.fillRect(0, 0, w, 24);
  ctx.fillStyle = "#000"; ctx.font = "14px sans-serif";
  ctx.fillText(`${R.meta.experiment} seed ${R.meta.seed}   t = ${tt.toFixed(2)} s   ${act}` + (dist.length ? `   ${dist[0].kind}` : ""), 8, 17);
  return videoCanvas.toDataURL("image/png");
};
state.timelineText = () => Array.from(document.querySelectorAll("#switches tbody tr")).map((tr) => tr.textContent);

async function main() {
  try {
    const inline = document.getElementById("replay-data"); // a standalone page carries its replay
    if (inline) R = JSON.parse(inline.textContent);
    else {
      const resp = await fetch("replay.json");
      if (!resp.ok) throw new Error(`replay.json: HTTP ${resp.status}`);
      R = await resp.json();
    }
  } catch (e) { el("loading").textContent = "could not load the replay: " + e.message; el("loading").className = "error"; state.error = String(e); return; }
  try {
    R.hold_s = 0.3;
    const m = R.meta;
    document.title = `replay: ${m.experiment} seed ${m.seed}`;
    el("title").textContent = `${m.experiment} · seed ${m.seed} · ${m.mode}`;
    el("verdict").textContent = (m.success ? "success" : "failure") + (m.fell ? ", fell" : "") + `, ${m.replans} replans`;
    el("verdict").className = m.success ? "ok" : "bad";
    const cont = el("scene"), box = cont.parentElement.getBoundingClientRect();
    const cssW = Math.max(480, Math.min(1000, Math.floor(box.width || 800))), cssH = Math.round(cssW * 0.6);
    cont.style.width = cssW + "px"; cont.style.height = cssH + "px";
    cont.width = cssW; cont.height = cssH;
    scene = new Scene(cont);
    const floor = R.scene.static.find((g) => g.type === "plane");
    R.scene.floor_z = floor ? floor.pos[2] : 0;
    const g2 = [];
    for (let k = -3; k <= 3.001; k += 0.25) { g2.push([k, -3, 0], [k, 3, 0], [k, -3, 0]); }
    for (let k = -3; k <= 3.001; k += 0.25) { g2.push([-3, k, 0], [3, k, 0], [-3, k, 0]); }
    grid = scene.lines(g2);
    pathLine = scene.lines(R.frames.base_pos_m);
    el("slider").max = R.frames.t_s.length - 1;
    el("slider").addEventListener("input", (e) => setFrame(parseInt(e.target.value, 10)));
    el("play").addEventListener("click", togglePlay);
    for (const id of ["timeline", "margins"]) {
      const c = el(id); let down = false;
      const go = (e) => { const r = c.getBoundingClientRect(); seekTime(timeFromX(c, (e.clientX - r.left) * c.width / r.width)); };
      c.addEventListener("mousedown", (e) => { down = true; go(e); });
      c.addEventListener("mousemove", (e) => { if (down) go(e); });
      window.addEventListener("mouseup", () => { down = false; });
    }
    window.addEventListener("keydown", (e) => {
      if (e.key === "ArrowRight") setFrame(state.frame + 1); else if (e.key === "ArrowLeft") setFrame(state.frame - 1); else if (e.key === " ") { e.preventDefault(); togglePlay(); }
    });
    drawTimelineBase(); drawMarginsBase(); fillTables(); buildStatus();
    state.nFrames = R.frames.t_s.length; state.primitives = [...new Set(R.timeline.map((s) => s.primitive))];
    render();
    el("loading").textContent = "";
    state.ready = true; state.readyMs = performance.now();
  } catch (e) { el("loading").textContent = "could not draw the replay: " + e.message; el("loading").className = "error"; state.error = String(e.stack || e); }
}
main();
