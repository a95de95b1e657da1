// The stick-figure animation of squatjump's report, drawn on a canvas from the recorded
// body poses. URL parameters: frame=N shows frame N, play=1 starts playing, selftest=1
// writes a JSON self-test into #selftest-result (console errors, page width, frame hashes),
// only=figure shows the stick figure alone (for a picture of one frame).
(function () {
  "use strict";
  var figures = JSON.parse(document.getElementById("figure-data").textContent);
  var params = new URLSearchParams(window.location.search);
  var canvas = document.getElementById("figure");
  var state = { fig: null, frame: 0, playing: false, speed: 0.25, simT: 0, last: 0, timer: null, box: null };

  function pose(f, i, k) {
    var o = i * 12 + k * 3;
    return [f.segments[o], f.segments[o + 1], f.segments[o + 2]];
  }
  function at(p, x, y) {
    var c = Math.cos(p[2]), s = Math.sin(p[2]);
    return [p[0] + c * x - s * y, p[1] + s * x + c * y];
  }
  function toeLink(f, i, l) {
    var o = (i * f.toe_links + l) * 3;
    return [f.toe[o], f.toe[o + 1], f.toe[o + 2]];
  }
  // Points of frame i: joints, head, toe chain, foot outline, barbell.
  function points(f, i) {
    var foot = pose(f, i, 0), sh = pose(f, i, 1), th = pose(f, i, 2), ub = pose(f, i, 3);
    var p = {
      outline: f.foot_outline.map(function (q) { return at(foot, q[0], q[1]); }),
      ankle: [sh[0], sh[1]],
      knee: [th[0], th[1]],
      hip: [ub[0], ub[1]],
      shankEnd: at(sh, f.shanks_m, 0),
      thighEnd: at(th, f.thighs_m, 0),
      head: at(ub, f.upper_m, 0),
      ball: at(foot, f.sole_length_m, 0),
      toe: [],
      bar: f.barbell_from_hip_m === null ? null : at(ub, f.barbell_from_hip_m, 0),
      plateY: f.plate_top_y[i]
    };
    for (var l = 0; l < f.toe_links; l++) {
      var q = toeLink(f, i, l);
      p.toe.push([[q[0], q[1]], at(q, f.toe_link_m, 0)]);
    }
    return p;
  }
  function bounds(f) {
    var b = { x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity };
    function add(q, r) {
      r = r || 0;
      b.x0 = Math.min(b.x0, q[0] - r); b.x1 = Math.max(b.x1, q[0] + r);
      b.y0 = Math.min(b.y0, q[1] - r); b.y1 = Math.max(b.y1, q[1] + r);
    }
    for (var i = 0; i < f.t.length; i++) {
      var p = points(f, i);
      p.outline.forEach(function (q) { add(q); });
      [p.ankle, p.knee, p.hip, p.shankEnd, p.thighEnd].forEach(function (q) { add(q); });
      add(p.head, 0.1);
      p.toe.forEach(function (s) { add(s[1]); });
      if (p.bar) { add(p.bar, f.plate_radius_m || 0.03); }
      add([p.ball[0], p.plateY - 0.04]);
    }
    var m = 0.12;
    b.x0 -= m; b.x1 += m; b.y0 -= 0.02; b.y1 += m;
    // Only the feet touch the ground: keep the view from the ground up.
    b.y0 = Math.max(b.y0, Math.min.apply(null, f.plate_top_y) - 0.08);
    // Room for the GRF arrow in front of the feet.
    b.x1 = Math.max(b.x1, b.x0 + 0.5 * (b.y1 - b.y0));
    return b;
  }
  function resize() {
    var f = state.fig, b = state.box;
    var w = Math.max(200, Math.round(canvas.parentNode.clientWidth || 360));
    var h = Math.round(w * Math.min(1.25, (b.y1 - b.y0) / (b.x1 - b.x0)));
    var dpr = window.devicePixelRatio || 1;
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
    canvas.style.height = h + "px";
    draw(state.frame);
    return f;
  }
  function draw(i) {
    var f = state.fig, b = state.box, ctx = canvas.getContext("2d");
    var W = canvas.width, H = canvas.height;
    var scale = Math.min(W / (b.x1 - b.x0), H / (b.y1 - b.y0));
    var ox = (W - scale * (b.x1 - b.x0)) / 2, oy = 0;
    function X(q) { return ox + (q[0] - b.x0) * scale; }
    function Y(q) { return H - oy - (q[1] - b.y0) * scale; }
    function line(a, c, width, color) {
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.lineCap = "round";
      ctx.beginPath(); ctx.moveTo(X(a), Y(a)); ctx.lineTo(X(c), Y(c)); ctx.stroke();
    }
    function dot(q, r, color) {
      ctx.fillStyle = color; ctx.beginPath(); ctx.arc(X(q), Y(q), r, 0, 2 * Math.PI); ctx.fill();
    }
    var p = points(f, i), u = scale / 100;
    ctx.clearRect(0, 0, W, H);
    // Ground and force plate: the ground's surface is the plate's top (a compliant plate
    // sinks under the load; the rigid ground is at y = 0).
    var ground = Y([0, p.plateY]);
    ctx.fillStyle = "#c9ced4";
    ctx.fillRect(0, ground, W, H - ground);
    var px0 = -0.1, px1 = f.sole_length_m + f.toe_links * f.toe_link_m + 0.1;
    ctx.fillStyle = "#8d99a6";
    ctx.fillRect(X([px0, 0]), Y([0, p.plateY]), (px1 - px0) * scale, 0.03 * scale);
    // Foot.
    ctx.fillStyle = "#f1d9b5"; ctx.strokeStyle = "#7a5a32"; ctx.lineWidth = Math.max(1, 0.6 * u);
    ctx.beginPath();
    p.outline.forEach(function (q, k) { if (k) { ctx.lineTo(X(q), Y(q)); } else { ctx.moveTo(X(q), Y(q)); } });
    ctx.closePath(); ctx.fill(); ctx.stroke();
    // Toe links.
    p.toe.forEach(function (s, k) {
      line(s[0], s[1], Math.max(2, 1.2 * u), k % 2 ? "#a0672b" : "#c98a3f");
      dot(s[0], Math.max(1.5, 0.5 * u), "#5b3a17");
    });
    // Segments.
    var seg = Math.max(3, 2.2 * u);
    line(p.ankle, p.shankEnd, seg, "#2f6db5");
    line(p.knee, p.thighEnd, seg, "#2f8f5b");
    line(p.hip, p.head, seg * 1.3, "#b5452f");
    dot(p.head, Math.max(6, 6 * u), "#b5452f");
    [p.ankle, p.knee, p.hip].forEach(function (q) { dot(q, Math.max(3, 1.4 * u), "#1d2329"); });
    // Barbell and plates.
    if (p.bar) {
      if (f.plate_radius_m > 0.03) {
        dot(p.bar, f.plate_radius_m * scale, "rgba(40,40,40,0.75)");
      }
      dot(p.bar, Math.max(3, 0.025 * scale), "#777");
    }
    // Ground reaction force from the centre of pressure.
    var fx = f.grf[3 * i], fy = f.grf[3 * i + 1], cop = f.grf[3 * i + 2];
    if (fy > 1) {
      var k = 0.4 / f.weight_n, o = [cop === null ? p.ball[0] : cop, p.plateY];
      var tip = [o[0] + fx * k, o[1] + fy * k];
      line(o, tip, Math.max(2, 1.2 * u), "#d62728");
      var a = Math.atan2(Y(tip) - Y(o), X(tip) - X(o)), hl = Math.max(8, 3 * u);
      ctx.fillStyle = "#d62728"; ctx.beginPath(); ctx.moveTo(X(tip), Y(tip));
      ctx.lineTo(X(tip) - hl * Math.cos(a - 0.4), Y(tip) - hl * Math.sin(a - 0.4));
      ctx.lineTo(X(tip) - hl * Math.cos(a + 0.4), Y(tip) - hl * Math.sin(a + 0.4));
      ctx.closePath(); ctx.fill();
    }
    // Time stamp.
    var t = f.t[i];
    ctx.fillStyle = "#1d2329";
    ctx.font = Math.round(Math.max(12, 4 * u)) + "px sans-serif";
    ctx.fillText((t >= 0 ? "+" : "") + t.toFixed(3) + " s" + (i === f.toe_off_frame ? "  toe-off" : ""), 8, Math.max(16, 5 * u));
  }
  function show(i) {
    var f = state.fig;
    state.frame = Math.max(0, Math.min(f.t.length - 1, i | 0));
    document.getElementById("slider").value = String(state.frame);
    var t = f.t[state.frame];
    document.getElementById("time").textContent = "t = " + (t >= 0 ? "+" : "") + t.toFixed(3) + " s";
    draw(state.frame);
  }
  function tick() {
    if (!state.playing) { return; }
    var now = performance.now(), f = state.fig;
    state.simT += (now - state.last) / 1000 * state.speed;
    state.last = now;
    var end = f.t[f.t.length - 1];
    if (state.simT > end) { state.simT = f.t[0]; }
    var i = state.frame;
    while (i + 1 < f.t.length && f.t[i + 1] <= state.simT) { i++; }
    if (f.t[i] > state.simT) { i = 0; while (i + 1 < f.t.length && f.t[i + 1] <= state.simT) { i++; } }
    show(i);
    state.timer = setTimeout(tick, 33);
  }
  function play() {
    if (state.playing) { return; }
    state.playing = true;
    state.simT = state.fig.t[state.frame];
    state.last = performance.now();
    document.getElementById("play").textContent = "Pause";
    state.timer = setTimeout(tick, 33);
  }
  function pause() {
    state.playing = false;
    if (state.timer !== null) { clearTimeout(state.timer); state.timer = null; }
    document.getElementById("play").textContent = "Play";
  }
  function choose(k) {
    state.fig = figures[k];
    state.box = bounds(state.fig);
    var s = document.getElementById("slider");
    s.max = String(state.fig.t.length - 1);
    resize();
    show(Math.min(state.frame, state.fig.t.length - 1));
  }
  function hash() {
    var d = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height).data;
    var h = 2166136261;
    for (var i = 0; i < d.length; i++) { h ^= d[i]; h = Math.imul(h, 16777619) >>> 0; }
    return h.toString(16);
  }
  function sleep(ms) { return new Promise(function (r) { setTimeout(r, ms); }); }
  function selftest() {
    var out = { errors: window.__errors, figures: figures.length };
    var de = document.documentElement;
    out.scroll_width = de.scrollWidth;
    out.client_width = de.clientWidth;
    out.inner_width = window.innerWidth;
    var row = document.querySelector('#summary tr[data-key="jump_height_m"]');
    var table = document.getElementById("summary");
    out.table_visible = !!table && table.getBoundingClientRect().height > 0;
    out.jump_height_row = row ? Array.prototype.map.call(row.cells, function (c) { return c.textContent; }) : null;
    var finish = function () {
      out.errors = window.__errors;
      var el = document.getElementById("selftest-result");
      el.textContent = JSON.stringify(out);
      el.setAttribute("data-done", "1");
      if (window.parent !== window) { window.parent.postMessage(JSON.stringify(out), "*"); }
    };
    if (!state.fig) { finish(); return; }
    var n = state.fig.t.length;
    out.frames = n;
    show(0); out.hash_first = hash();
    show(Math.floor(n / 2)); out.hash_middle = hash();
    show(0);
    play();
    var f0 = state.frame, h0 = hash();
    sleep(800).then(function () {
      out.play_frames = [f0, state.frame];
      out.play_hashes = [h0, hash()];
      pause();
      finish();
    });
  }
  if (params.get("only") === "figure") { document.body.className += " only-figure"; }
  if (figures.length && canvas) {
    document.getElementById("play").addEventListener("click", function () {
      if (state.playing) { pause(); } else { play(); }
    });
    document.getElementById("slider").addEventListener("input", function (e) {
      pause(); show(parseInt(e.target.value, 10));
    });
    document.getElementById("speed").addEventListener("change", function (e) {
      state.speed = parseFloat(e.target.value);
      state.simT = state.fig.t[state.frame];
    });
    var run = document.getElementById("run");
    if (run) { run.addEventListener("change", function (e) { pause(); choose(parseInt(e.target.value, 10)); }); }
    window.addEventListener("resize", resize);
    choose(0);
    if (params.has("frame")) { show(parseInt(params.get("frame"), 10) || 0); }
    if (params.get("play") === "1") { play(); }
  }
  if (params.get("selftest") === "1") { selftest(); }
})();
