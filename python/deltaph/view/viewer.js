/* deltaph view: draws the scene (the JSON element "deltaph-scene") on a 2-D canvas (orthographic,
   z up, equal scale on every axis), animated over its frames. No library, no network: the page
   works from a file. Geometry comes precomputed from Python (deltaph.view.scene.Scene.frames);
   this script only projects, sorts by depth and paints it. */
(function () {
  "use strict";
  var S = JSON.parse(document.getElementById("deltaph-scene").textContent);
  var C = S.colors;
  var canvas = document.getElementById("view");
  var ctx = canvas.getContext("2d");
  var tl = document.getElementById("timeline");
  var tctx = tl.getContext("2d");
  var slider = document.getElementById("time");
  var playBtn = document.getElementById("play");
  var clock = document.getElementById("clock");
  var speedSel = document.getElementById("speed");
  var nowEl = document.getElementById("now");
  var T = S.t;
  var N = T.length;
  var t0 = T[0];
  var t1 = T[N - 1];

  // ---- vectors -------------------------------------------------------------------------------
  function add(a, b) { return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]; }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function mul(a, k) { return [a[0] * k, a[1] * k, a[2] * k]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function boxCorners(lo, hi) {
    var out = [];
    for (var i = 0; i < 8; i++) out.push([i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]]);
    return out;
  }
  var BOX_FACES = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]];
  var BOX_EDGES = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]];
  function rgba(hex, a) {
    var n = parseInt(hex.slice(1), 16);
    return "rgba(" + ((n >> 16) & 255) + "," + ((n >> 8) & 255) + "," + (n & 255) + "," + a + ")";
  }

  // ---- the extent of everything drawn (for the camera's fit) ----------------------------------
  var pts = [];
  S.robots.forEach(function (r) {
    r.base.forEach(function (p) { pts.push(p); });
    r.plate.forEach(function (p) { pts.push(p); });
    r.p.forEach(function (p) { pts.push(p); });
    r.elbows.forEach(function (e) { e.forEach(function (p) { pts.push(p); }); });
  });
  S.boxes.forEach(function (b) { pts.push(b.min, b.max); });
  S.belts.forEach(function (b) { b.corners.forEach(function (p) { pts.push(p); }); });
  S.paths.forEach(function (p) { p.points.forEach(function (q) { pts.push(q); }); });
  S.markers.forEach(function (m) { pts.push(m.pos); });
  S.parts.forEach(function (p) { p.pos.forEach(function (q) { if (q) pts.push(q); }); });
  var work = [];
  S.boxes.forEach(function (b) { work.push(b.min, b.max); });
  S.paths.forEach(function (p) { p.points.forEach(function (q) { work.push(q); }); });
  S.markers.forEach(function (m) { work.push(m.pos); });
  if (!pts.length) pts.push([0, 0, 0]);
  if (!work.length) work = pts;
  function bounds(list) {
    var a = [Infinity, Infinity, Infinity];
    var b = [-Infinity, -Infinity, -Infinity];
    list.forEach(function (p) {
      for (var k = 0; k < 3; k++) { a[k] = Math.min(a[k], p[k]); b[k] = Math.max(b[k], p[k]); }
    });
    return [a, b];
  }
  var all = bounds(pts);
  var lo = all[0];
  var hi = all[1];
  // what the camera frames: "all" (the whole robot and cell) or "work" (the path, boxes and
  // markers, with a margin): its centre and its corners
  var FITS = {};
  FITS.all = { centre: mul(add(lo, hi), 0.5), hull: boxCorners(lo, hi) };
  (function () {
    var w = bounds(work);
    var pad = Math.max(w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2], 0.02) * 0.15;
    var a = sub(w[0], [pad, pad, pad]), b = add(w[1], [pad, pad, pad]);
    FITS.work = { centre: mul(add(a, b), 0.5), hull: boxCorners(a, b) };
  })();
  var centre = FITS.all.centre;
  var hull = FITS.all.hull;

  // ---- the camera: azimuth and elevation about the centre, a zoom and a pan ---------------------
  var cam = { az: S.camera[0], el: S.camera[1], zoom: 1, pan: [0, 0] };
  var W = 0, H = 0, DPR = 1, basis;
  function setBasis() {
    var a = (cam.az * Math.PI) / 180;
    var e = (cam.el * Math.PI) / 180;
    var eye = [Math.cos(e) * Math.cos(a), Math.cos(e) * Math.sin(a), Math.sin(e)];
    var right = [-Math.sin(a), Math.cos(a), 0];
    var up = cross(eye, right);
    var xs = hull.map(function (p) { return dot(sub(p, centre), right); });
    var ys = hull.map(function (p) { return dot(sub(p, centre), up); });
    var spanX = Math.max.apply(null, xs) - Math.min.apply(null, xs);
    var spanY = Math.max.apply(null, ys) - Math.min.apply(null, ys);
    var fit = Math.min((W * 0.6) / Math.max(spanX, 1e-6), (H * 0.68) / Math.max(spanY, 1e-6));
    basis = { eye: eye, right: right, up: up, scale: fit * cam.zoom };
  }
  function project(p) {
    var d = sub(p, centre);
    return [W / 2 + cam.pan[0] + dot(d, basis.right) * basis.scale, H * 0.58 + cam.pan[1] - dot(d, basis.up) * basis.scale, dot(d, basis.eye)];
  }

  // ---- the primitives of one frame, painted back to front -------------------------------------
  var prims;
  function line(a, b, color, width, dash, alpha) {
    prims.push({ k: "l", p: [a, b], c: color, w: width, d: dash, a: alpha === undefined ? 1 : alpha, z: (dot(sub(a, centre), basis.eye) + dot(sub(b, centre), basis.eye)) / 2 });
  }
  function poly(ps, fill, alpha, stroke, zbias) {
    var z = 0;
    ps.forEach(function (p) { z += dot(sub(p, centre), basis.eye); });
    prims.push({ k: "f", p: ps, c: fill, a: alpha, s: stroke, z: z / ps.length + (zbias || 0) });
  }
  function dotAt(p, radius, color, ring, zbias) {
    prims.push({ k: "d", p: [p], r: radius, c: color, ring: ring, z: dot(sub(p, centre), basis.eye) + (zbias || 0) });
  }
  function label(p, text, color) {
    prims.push({ k: "t", p: [p], c: color, text: text, z: 1e9 });
  }
  function boxPrims(lo2, hi2, color, alpha) {
    var c = boxCorners(lo2, hi2);
    BOX_FACES.forEach(function (f) { poly(f.map(function (i) { return c[i]; }), color, alpha, null); });
    BOX_EDGES.forEach(function (e) { line(c[e[0]], c[e[1]], color, 1, false, Math.min(1, alpha + 0.45)); });
  }

  var frame = 0;
  function build(i) {
    prims = [];
    var t = T[i];
    S.belts.forEach(function (b) {
      poly(b.corners, b.color, 0.22, b.color, -1e-4);
      var shift = (((b.speed * (t - t0)) % b.pitch) + b.pitch) % b.pitch;
      var half = mul(b.across, b.width / 2);
      for (var s = shift; s <= b.length; s += b.pitch) {
        var q = add(b.start, mul(b.dir, s));
        line(sub(q, half), add(q, half), b.color, 1, false, 0.55);
      }
      var tip = add(b.start, mul(b.dir, b.length));
      line(add(b.start, mul(b.dir, b.length * 0.85)), tip, b.color, 3, false, 0.9);
    });
    S.boxes.forEach(function (b) { boxPrims(b.min, b.max, b.color, b.opacity); });
    S.parts.forEach(function (p) {
      var q = p.pos[i];
      if (q) boxPrims(add(q, p.min), add(q, p.max), p.color, 0.75);
    });
    S.paths.forEach(function (p) {
      for (var k = 1; k < p.points.length; k++) {
        var done = p.times === null || p.times[k] <= t + 1e-9;
        line(p.points[k - 1], p.points[k], p.color, done ? p.width : p.width * 0.6, p.dashed, p.times === null ? 0.85 : done ? 1 : 0.3);
      }
    });
    S.markers.forEach(function (m) {
      var hot = m.time !== null && Math.abs(m.time - t) <= Math.max(0.02 * (t1 - t0), (t1 - t0) / Math.max(N - 1, 1));
      dotAt(m.pos, hot ? m.size * 1.9 : m.size, m.color, hot, 1e-3);
      label(m.pos, m.label, m.color);
    });
    S.robots.forEach(function (r) {
      poly(r.plate, C.base, 0.55, C.base);
      r.base.forEach(function (b, k) {
        var ax = mul(r.axes[k], r.R * 0.22);
        line(sub(b, ax), add(b, ax), C.motor, 7, false, 1);
      });
      var p = r.p[i];
      poly(r.platform.map(function (q) { return add(p, q); }), C.platform, 0.85, C.platform);
      for (var k = 0; k < 3; k++) {
        var e = r.elbows[i][k];
        var j = r.joints[i][k];
        line(r.base[k], e, C.upper_arm, 6, false, 1);
        var g = mul(r.axes[k], r.rod_gap / 2);
        line(sub(e, g), sub(j, g), C.forearm, 2, false, 1);
        line(add(e, g), add(j, g), C.forearm, 2, false, 1);
        line(sub(e, g), add(e, g), C.forearm, 2, false, 1);
        dotAt(e, 3.5, C.upper_arm, false, 0);
      }
      var tool = add(p, r.tool);
      if (r.tool[0] || r.tool[1] || r.tool[2]) line(p, tool, C.tcp, 3, false, 1);
      dotAt(tool, 3.5, C.tcp, false, 1e-3);
      label(r.origin, r.name, C.base);
    });
  }

  function paint() {
    setBasis();
    build(frame);
    ctx.setTransform(DPR, 0, 0, DPR, 0, 0);
    ctx.clearRect(0, 0, W, H);
    ground();
    prims.sort(function (a, b) { return a.z - b.z; });
    ctx.lineCap = "round";
    ctx.lineJoin = "round";
    prims.forEach(function (q) {
      var s = q.p.map(project);
      if (q.k === "l") {
        ctx.strokeStyle = rgba(q.c, q.a);
        ctx.lineWidth = q.w;
        ctx.setLineDash(q.d ? [6, 5] : []);
        ctx.beginPath();
        ctx.moveTo(s[0][0], s[0][1]);
        ctx.lineTo(s[1][0], s[1][1]);
        ctx.stroke();
      } else if (q.k === "f") {
        ctx.setLineDash([]);
        ctx.fillStyle = rgba(q.c, q.a);
        ctx.beginPath();
        s.forEach(function (v, n) { if (n) ctx.lineTo(v[0], v[1]); else ctx.moveTo(v[0], v[1]); });
        ctx.closePath();
        ctx.fill();
        if (q.s) { ctx.strokeStyle = rgba(q.s, 1); ctx.lineWidth = 1.2; ctx.stroke(); }
      } else if (q.k === "d") {
        ctx.setLineDash([]);
        ctx.fillStyle = q.c;
        ctx.beginPath();
        ctx.arc(s[0][0], s[0][1], q.r, 0, 2 * Math.PI);
        ctx.fill();
        if (q.ring) { ctx.strokeStyle = q.c; ctx.lineWidth = 2; ctx.beginPath(); ctx.arc(s[0][0], s[0][1], q.r + 5, 0, 2 * Math.PI); ctx.stroke(); }
      } else {
        ctx.fillStyle = q.c;
        ctx.font = "12px system-ui, 'DejaVu Sans', sans-serif";
        ctx.fillText(q.text, s[0][0] + 8, s[0][1] - 6);
      }
    });
    triad();
    status();
    timeline();
  }

  // a faint square grid on the lowest level of the scene, and the axes' directions in a corner
  function ground() {
    var z = lo[2];
    var span = Math.max(hi[0] - lo[0], hi[1] - lo[1], 0.2) * 0.75;
    var step = Math.pow(10, Math.floor(Math.log10(span / 2)));
    if (span / step > 12) step *= 5;
    else if (span / step > 6) step *= 2;
    var x0 = Math.floor((centre[0] - span) / step) * step;
    var y0 = Math.floor((centre[1] - span) / step) * step;
    ctx.strokeStyle = "rgba(134,142,150,0.28)";
    ctx.lineWidth = 1;
    ctx.setLineDash([]);
    ctx.beginPath();
    for (var x = x0; x <= centre[0] + span + 1e-9; x += step) {
      var a = project([x, y0, z]), b = project([x, centre[1] + span, z]);
      ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]);
    }
    for (var y = y0; y <= centre[1] + span + 1e-9; y += step) {
      var c = project([x0, y, z]), d = project([centre[0] + span, y, z]);
      ctx.moveTo(c[0], c[1]); ctx.lineTo(d[0], d[1]);
    }
    ctx.stroke();
    ctx.fillStyle = "#868e96";
    ctx.font = "11px system-ui, 'DejaVu Sans', sans-serif";
    var g = project([x0, y0, z]);
    ctx.fillText("grid " + Math.round(step * 1000) + " mm", g[0] + 4, g[1] + 14);
  }
  function triad() {
    var o = [46, H - 46];
    [["x", [1, 0, 0], "#c92a2a"], ["y", [0, 1, 0], "#2f9e44"], ["z", [0, 0, 1], "#1c7ed6"]].forEach(function (a) {
      var dx = dot(a[1], basis.right) * 30, dy = -dot(a[1], basis.up) * 30;
      ctx.strokeStyle = a[2]; ctx.fillStyle = a[2]; ctx.lineWidth = 2; ctx.setLineDash([]);
      ctx.beginPath(); ctx.moveTo(o[0], o[1]); ctx.lineTo(o[0] + dx, o[1] + dy); ctx.stroke();
      ctx.font = "bold 12px system-ui, 'DejaVu Sans', sans-serif";
      ctx.fillText(a[0], o[0] + dx * 1.25 - 4, o[1] + dy * 1.25 + 4);
    });
  }

  // ---- the text panels and the timeline -------------------------------------------------------
  document.getElementById("title").textContent = S.title;
  var lines = document.getElementById("lines");
  S.info.forEach(function (s) { var d = document.createElement("div"); d.textContent = s; lines.appendChild(d); });
  var warns = document.getElementById("warnings");
  S.warnings.forEach(function (s) { var d = document.createElement("div"); d.textContent = s; warns.appendChild(d); });
  var legend = document.getElementById("legend");
  S.legend.forEach(function (e) {
    var d = document.createElement("div");
    var i = document.createElement("i");
    i.className = e.kind;
    if (e.kind === "fill" || e.kind === "dot") i.style.background = e.color;
    i.style.borderColor = e.color;
    d.appendChild(i);
    d.appendChild(document.createTextNode(e.label));
    legend.appendChild(d);
  });
  function fmt(x, n) { return (x >= 0 ? " " : "") + x.toFixed(n); }
  function status() {
    var t = T[frame];
    var txt = "t = " + t.toFixed(4) + " s";
    var active = S.spans.filter(function (s) { return t >= s.start - 1e-12 && t <= s.end + 1e-12; });
    if (active.length) txt += "   " + active.map(function (s) { return (s.lane ? s.lane + ": " : "") + s.label; }).join(", ");
    S.robots.forEach(function (r) {
      var p = r.p[frame], th = r.theta[frame];
      txt += "\n" + r.name + "  TCP (" + [0, 1, 2].map(function (k) { return fmt((p[k] + r.tool[k]) * 1000, 1); }).join(",") + ") mm";
      txt += "   θ (" + th.map(function (v) { return fmt((v * 180) / Math.PI, 2); }).join(",") + ")°";
    });
    nowEl.textContent = txt;
    S.markers.forEach(function (m) {
      if (m.time !== null && Math.abs(m.time - t) <= (t1 - t0) / Math.max(N - 1, 1) && m.detail) {
        var hot = document.createElement("div");
        hot.className = "hot";
        hot.textContent = m.detail;
        nowEl.appendChild(hot);
      }
    });
    clock.textContent = t.toFixed(3) + " / " + t1.toFixed(3) + " s";
    slider.value = String(frame);
  }
  var lanes = [];
  S.spans.forEach(function (s) { if (lanes.indexOf(s.lane) < 0) lanes.push(s.lane); });
  var SPAN_COLORS = ["#d0ebff", "#d3f9d8", "#fff3bf", "#ffe3e3", "#e5dbff", "#c5f6fa"];
  function timeline() {
    var w = tl.clientWidth, h = tl.clientHeight;
    tl.width = Math.round(w * DPR);
    tl.height = Math.round(h * DPR);
    tctx.setTransform(DPR, 0, 0, DPR, 0, 0);
    tctx.clearRect(0, 0, w, h);
    var x = function (t) { return t1 > t0 ? ((t - t0) / (t1 - t0)) * w : 0; };
    var lh = lanes.length ? (h - 4) / lanes.length : h;
    S.spans.forEach(function (s, n) {
      var y = 2 + lanes.indexOf(s.lane) * lh;
      tctx.fillStyle = SPAN_COLORS[n % SPAN_COLORS.length];
      tctx.fillRect(x(s.start), y, Math.max(1, x(s.end) - x(s.start)), lh - 1);
      tctx.strokeStyle = "#adb5bd";
      tctx.strokeRect(x(s.start), y, Math.max(1, x(s.end) - x(s.start)), lh - 1);
      tctx.fillStyle = "#495057";
      tctx.font = "10px system-ui, 'DejaVu Sans', sans-serif";
      var txt = s.label;
      if (tctx.measureText(txt).width < x(s.end) - x(s.start) - 4) tctx.fillText(txt, x(s.start) + 3, y + lh / 2 + 3);
    });
    S.markers.forEach(function (m) {
      if (m.time === null) return;
      tctx.fillStyle = m.color;
      tctx.fillRect(x(m.time) - 1.5, 0, 3, h);
    });
    tctx.fillStyle = "#212529";
    tctx.fillRect(x(T[frame]) - 1, 0, 2, h);
  }

  // ---- playback -------------------------------------------------------------------------------
  [0.05, 0.1, 0.25, 0.5, 1].forEach(function (v) {
    var o = document.createElement("option");
    o.value = String(v);
    o.textContent = v + "×";
    if (v === S.speed) o.selected = true;
    speedSel.appendChild(o);
  });
  slider.max = String(N - 1);
  var playing = N > 1;
  var simT = t0;
  var last = null;
  function frameAt(t) {
    var lo2 = 0, hi2 = N - 1;
    while (hi2 - lo2 > 1) { var m = (lo2 + hi2) >> 1; if (T[m] <= t) lo2 = m; else hi2 = m; }
    return t - T[lo2] <= T[hi2] - t ? lo2 : hi2;
  }
  function setPlaying(on) {
    playing = on && N > 1;
    playBtn.innerHTML = playing ? "&#10074;&#10074;" : "&#9654;";
    last = null;
  }
  function tick(now) {
    if (playing) {
      if (last !== null) {
        simT += ((now - last) / 1000) * parseFloat(speedSel.value);
        if (simT > t1) simT = t0 + ((simT - t0) % Math.max(t1 - t0, 1e-9));
        var f = frameAt(simT);
        if (f !== frame) { frame = f; paint(); }
      }
      last = now;
    }
    window.requestAnimationFrame(tick);
  }
  playBtn.addEventListener("click", function () { setPlaying(!playing); });
  slider.addEventListener("input", function () { setPlaying(false); frame = parseInt(slider.value, 10); simT = T[frame]; paint(); });
  function seek(ev) {
    var r = tl.getBoundingClientRect();
    frame = frameAt(t0 + ((ev.clientX - r.left) / r.width) * (t1 - t0));
    simT = T[frame];
    setPlaying(false);
    paint();
  }
  tl.addEventListener("mousedown", seek);
  document.addEventListener("keydown", function (ev) {
    if (ev.key === " ") { ev.preventDefault(); setPlaying(!playing); }
    else if (ev.key === "ArrowRight" || ev.key === "ArrowLeft") {
      setPlaying(false);
      frame = Math.max(0, Math.min(N - 1, frame + (ev.key === "ArrowRight" ? 1 : -1)));
      simT = T[frame];
      paint();
    }
  });

  // ---- mouse: drag rotates, shift- or right-drag pans, the wheel zooms ---------------------------
  var drag = null;
  canvas.addEventListener("contextmenu", function (ev) { ev.preventDefault(); });
  canvas.addEventListener("pointerdown", function (ev) {
    drag = { x: ev.clientX, y: ev.clientY, pan: ev.shiftKey || ev.button === 2 };
    canvas.classList.add("dragging");
    canvas.setPointerCapture(ev.pointerId);
  });
  canvas.addEventListener("pointermove", function (ev) {
    if (!drag) return;
    var dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
    drag.x = ev.clientX;
    drag.y = ev.clientY;
    if (drag.pan) { cam.pan[0] += dx; cam.pan[1] += dy; }
    else { cam.az -= dx * 0.4; cam.el = Math.max(-89, Math.min(89, cam.el + dy * 0.4)); }
    paint();
  });
  canvas.addEventListener("pointerup", function () { drag = null; canvas.classList.remove("dragging"); });
  canvas.addEventListener("wheel", function (ev) {
    ev.preventDefault();
    cam.zoom *= Math.exp(-ev.deltaY * 0.0015);
    paint();
  }, { passive: false });
  var VIEWS = { "3d": [S.camera[0], S.camera[1]], front: [-90, 0], side: [0, 0], top: [-90, 89.9] };
  function view(name) {
    if (name === "all" || name === "work") {
      centre = FITS[name].centre;
      hull = FITS[name].hull;
    } else {
      cam.az = VIEWS[name][0];
      cam.el = VIEWS[name][1];
    }
    cam.zoom = 1;
    cam.pan = [0, 0];
    paint();
  }
  canvas.addEventListener("dblclick", function () { view("3d"); });
  Array.prototype.forEach.call(document.querySelectorAll("#views button"), function (b) {
    b.addEventListener("click", function () { view(b.getAttribute("data-view")); });
  });

  function resize() {
    DPR = window.devicePixelRatio || 1;
    W = canvas.clientWidth;
    H = canvas.clientHeight;
    canvas.width = Math.round(W * DPR);
    canvas.height = Math.round(H * DPR);
    paint();
  }
  window.addEventListener("resize", resize);

  // #t=SECONDS opens the page paused at that time (a still for a screenshot or a report)
  // #work frames the work area first
  if (/(?:^|[#&])work(?:&|$)/.test(window.location.hash)) { centre = FITS.work.centre; hull = FITS.work.hull; }
  var m = /(?:^|[#&])t=([0-9.eE+-]+)/.exec(window.location.hash);
  if (m && isFinite(parseFloat(m[1]))) {
    frame = frameAt(parseFloat(m[1]));
    simT = T[frame];
    setPlaying(false);
  } else setPlaying(playing);
  resize();
  document.documentElement.setAttribute("data-deltaph-ready", String(N));
  window.requestAnimationFrame(tick);
})();
