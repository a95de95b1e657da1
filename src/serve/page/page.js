// The page of `squatjump serve`: inputs that rerun the jump on the server (POST /api/run,
// the CLI's --set syntax), the stick figure, the charts and the summary beside the measured
// values, a pinned run drawn under the next ones, and the downloads. No other server is
// contacted. document.body.dataset.runs counts the runs drawn (for tests).
(function () {
  "use strict";
  var COLORS = { hip: "#1f77b4", knee: "#d62728", ankle: "#2ca02c", grf: "#333", measured: "#ff7f0e" };
  var JOINTS = ["hip", "knee", "ankle"];
  var $ = function (id) { return document.getElementById(id); };
  var state = {
    scenes: null, controls: null, values: {}, model: null, contact: null, contactValues: {},
    run: null, pin: null, frame: 0, playing: false, timer: null,
    inFlight: false, queued: false
  };

  // ---- requests -------------------------------------------------------------------------
  function ronFloat(v) {
    var s = String(v);
    return /[.eE]/.test(s) ? s : s + ".0";
  }
  function sameValue(a, b) { return Math.abs(a - b) <= 1e-12 * Math.max(1, Math.abs(b)); }
  // The request body of what is on screen: the changed inputs as --set, the load, the
  // time step and the contact as their own fields.
  function requestBody() {
    var c = state.controls, body = { scene: c.name, set: [] };
    c.groups.forEach(function (g) {
      g.inputs.forEach(function (i) {
        var v = state.values[i.path];
        if (sameValue(v, i.value)) { return; }
        if (i.path === "load") { body.load = v; } else if (i.path === "dt") { body.dt = v; } else { body.set.push(i.path + "=" + ronFloat(v)); }
      });
    });
    if (state.model !== c.model) { body.model = state.model; }
    if (state.contact !== c.contact) { body.contact = state.contact; }
    c.contacts.forEach(function (k) {
      var changed = k.inputs.filter(function (i) { return !sameValue(state.contactValues[i.path], i.value); });
      if (!changed.length) { return; }
      if (k.inputs[0].path.indexOf("contact_settings.") === 0) {
        var floats = {};
        k.inputs.forEach(function (i) { floats[i.path.split(".").pop()] = state.contactValues[i.path]; });
        var parts = Object.keys(k.fields).map(function (f) {
          return f + ": " + (f in floats ? ronFloat(floats[f]) : String(k.fields[f]));
        });
        body.set.push("contact_settings." + k.name + "=" + k.variant + "(" + parts.join(", ") + ")");
      } else {
        changed.forEach(function (i) { body.set.push(i.path + "=" + ronFloat(state.contactValues[i.path])); });
      }
    });
    return body;
  }
  function post(path, body) {
    return fetch(path, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) })
      .then(function (r) {
        if (r.ok) { return r; }
        return r.text().then(function (t) { throw new Error(t.trim()); });
      });
  }
  function showError(text) {
    var e = $("error");
    e.textContent = text || "";
    e.hidden = !text;
    $("results").classList.toggle("stale", !!text);
    $("charts").classList.toggle("stale", !!text);
  }
  // Reruns the jump: first to toe-off (the push-off's answer, fast), then to landing (the
  // flight too). A change made while a run is in flight is sent when it is back, and a
  // landing answer older than the last change is not drawn.
  function rerun() {
    if (state.inFlight) { state.queued = true; return; }
    state.inFlight = true;
    var body = requestBody(), t0 = performance.now();
    $("status").textContent = "running…";
    body.until = "toe-off";
    post("/api/run", body).then(function (r) { return r.json(); }).then(function (run) {
      var pushOff = Math.round(performance.now() - t0);
      draw(run, run.title + " — push-off in " + pushOff + " ms, flight…");
      if (state.queued) { return; }
      body.until = "landing";
      return post("/api/run", body).then(function (r) { return r.json(); }).then(function (full) {
        if (state.queued) { return; }
        draw(full, full.title + " — push-off in " + pushOff + " ms, to landing in " + Math.round(performance.now() - t0) + " ms");
      });
    }).catch(function (e) {
      showError(e.message);
      $("status").textContent = "the server refused the last change";
    }).then(function () {
      state.inFlight = false;
      if (state.queued) { state.queued = false; rerun(); }
    });
  }
  function draw(run, status) {
    state.run = run;
    showError("");
    $("status").textContent = status;
    drawRun();
    document.body.dataset.runs = String(Number(document.body.dataset.runs) + 1);
    document.body.dataset.until = run.until;
  }
  function download(path, fallback) {
    post(path, requestBody()).then(function (r) {
      var cd = r.headers.get("Content-Disposition") || "";
      var m = /filename="([^"]+)"/.exec(cd);
      return r.blob().then(function (b) {
        var a = document.createElement("a");
        a.href = URL.createObjectURL(b);
        a.download = m ? m[1] : fallback;
        document.body.appendChild(a);
        a.click();
        setTimeout(function () { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
      });
    }).catch(function (e) { showError(e.message); });
  }

  // ---- searches -------------------------------------------------------------------------
  // Starts `match` or `optimize` on the server from what is on screen, follows its progress
  // and, when it ends (or is cancelled), puts its best timings into the inputs and reruns.
  function startSearch(kind) {
    var body = requestBody();
    body.budget = Number($("budget").value);
    post("/api/" + kind, body).then(function () {
      $("cancel").disabled = false;
      $("match").disabled = $("optimize").disabled = true;
      pollSearch();
    }).catch(function (e) { showError(e.message); });
  }
  function pollSearch() {
    fetch("/api/job").then(function (r) { return r.json(); }).then(function (j) {
      $("search-progress").max = j.budget || 1;
      $("search-progress").value = j.evaluations || 0;
      var best = j.best_score === null || j.best_score === undefined ? "–" : j.best_score.toFixed(3);
      $("search-status").textContent = j.kind + ": " + j.state + ", " + (j.evaluations || 0) + " of " + j.budget + " evaluations, best score " + best;
      document.body.dataset.search = j.state;
      if (j.state === "running") { setTimeout(pollSearch, 250); return; }
      $("cancel").disabled = true;
      $("match").disabled = $("optimize").disabled = false;
      if (j.state === "failed") { showError(j.error); return; }
      if (j.values && j.scene === state.controls.name) { applyValues(j.values); rerun(); }
    }).catch(function (e) { showError("cannot follow the search: " + e.message); });
  }
  function applyValues(values) {
    Object.keys(values).forEach(function (path) {
      if (!(path in state.values)) { return; }
      state.values[path] = values[path];
      document.querySelectorAll('input[data-path="' + path + '"]').forEach(function (el) {
        var i = inputOf(path);
        el.value = String(+(values[path] * i.scale).toPrecision(6));
      });
    });
  }
  function inputOf(path) {
    var found = null;
    state.controls.groups.forEach(function (g) { g.inputs.forEach(function (i) { if (i.path === path) { found = i; } }); });
    return found;
  }

  // ---- inputs ---------------------------------------------------------------------------
  function inputRow(i, values, onChange) {
    var row = document.createElement("div");
    row.className = "row";
    var label = document.createElement("span");
    label.textContent = i.label;
    var range = document.createElement("input");
    range.type = "range";
    var box = document.createElement("input");
    box.type = "number";
    box.dataset.path = i.path;
    range.dataset.path = i.path;
    box.id = "in-" + i.path.replace(/[^a-zA-Z0-9]/g, "-");
    var s = i.scale;
    [range, box].forEach(function (el) {
      el.min = String(i.min * s);
      el.max = String(i.max * s);
      el.step = "any";
      el.value = String(+(values[i.path] * s).toPrecision(6));
    });
    range.step = String((i.max - i.min) * s / 200);
    var unit = document.createElement("span");
    unit.className = "unit";
    unit.textContent = i.unit;
    function set(from, other) {
      var v = Number(from.value);
      if (!isFinite(v) || from.value === "") { return; }
      other.value = from.value;
      values[i.path] = v / s;
      onChange();
    }
    range.addEventListener("input", function () { set(range, box); });
    box.addEventListener("input", function () { set(box, range); });
    row.append(label, range, box, unit);
    return row;
  }
  function buildContactInputs() {
    var holder = $("contact-inputs");
    holder.textContent = "";
    var k = state.controls.contacts.find(function (c) { return c.name === state.contact; });
    if (!k) { return; }
    k.inputs.forEach(function (i) { holder.appendChild(inputRow(i, state.contactValues, rerun)); });
  }
  function buildControls() {
    var c = state.controls, groups = $("groups");
    groups.textContent = "";
    state.values = {};
    state.contactValues = {};
    c.groups.forEach(function (g) {
      var fs = document.createElement("fieldset");
      var lg = document.createElement("legend");
      lg.textContent = g.title;
      fs.appendChild(lg);
      g.inputs.forEach(function (i) {
        state.values[i.path] = i.value;
        fs.appendChild(inputRow(i, state.values, rerun));
      });
      groups.appendChild(fs);
    });
    c.contacts.forEach(function (k) { k.inputs.forEach(function (i) { state.contactValues[i.path] = i.value; }); });
    var sel = $("contact");
    sel.textContent = "";
    c.contacts.forEach(function (k) {
      var o = document.createElement("option");
      o.value = o.textContent = k.name;
      sel.appendChild(o);
    });
    state.contact = c.contact;
    sel.value = c.contact;
    state.model = c.model;
    $("model").value = c.model;
    buildContactInputs();
  }
  function selectScene(name) {
    state.controls = state.scenes.scenes.find(function (s) { return s.name === name; });
    $("scene").value = name;
    buildControls();
    rerun();
  }

  // ---- stick figure ---------------------------------------------------------------------
  function segment(f, i, k) { var o = i * 12 + k * 3; return [f.segments[o], f.segments[o + 1], f.segments[o + 2]]; }
  function at(p, x, y) { var c = Math.cos(p[2]), s = Math.sin(p[2]); return [p[0] + c * x - s * y, p[1] + s * x + c * y]; }
  function figureBox(f) {
    var b = { x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity };
    for (var i = 0; i < f.t.length; i++) {
      var ub = segment(f, i, 3), head = at(ub, f.upper_m, 0), foot = segment(f, i, 0);
      [head, [foot[0], foot[1]], at(foot, f.sole_length_m, 0)].forEach(function (q) {
        b.x0 = Math.min(b.x0, q[0]); b.x1 = Math.max(b.x1, q[0]);
        b.y0 = Math.min(b.y0, q[1]); b.y1 = Math.max(b.y1, q[1]);
      });
    }
    b.x0 -= 0.35; b.x1 += 0.35; b.y0 = Math.min(b.y0, 0) - 0.05; b.y1 += 0.12;
    return b;
  }
  function drawPose(ctx, f, i, tr, color, width) {
    var foot = segment(f, i, 0), sh = segment(f, i, 1), th = segment(f, i, 2), ub = segment(f, i, 3);
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.lineJoin = "round"; ctx.lineCap = "round";
    ctx.beginPath();
    f.foot_outline.forEach(function (q, k) { var p = tr(at(foot, q[0], q[1])); if (k) { ctx.lineTo(p[0], p[1]); } else { ctx.moveTo(p[0], p[1]); } });
    ctx.closePath(); ctx.stroke();
    var o = i * f.toe_links * 3;
    ctx.beginPath();
    for (var l = 0; l < f.toe_links; l++) {
      var q = [f.toe[o + 3 * l], f.toe[o + 3 * l + 1], f.toe[o + 3 * l + 2]];
      var a = tr([q[0], q[1]]), b = tr(at(q, f.toe_link_m, 0));
      ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]);
    }
    ctx.stroke();
    var chain = [[sh[0], sh[1]], [th[0], th[1]], [ub[0], ub[1]], at(ub, f.upper_m, 0)].map(tr);
    ctx.beginPath();
    chain.forEach(function (p, k) { if (k) { ctx.lineTo(p[0], p[1]); } else { ctx.moveTo(p[0], p[1]); } });
    ctx.stroke();
    if (f.barbell_from_hip_m !== null) {
      var bar = tr(at(ub, f.barbell_from_hip_m, 0));
      ctx.beginPath(); ctx.arc(bar[0], bar[1], Math.max(3, (f.plate_radius_m || 0.03) * tr.scale), 0, 2 * Math.PI); ctx.stroke();
    }
  }
  // The frame of a figure nearest to time t (s from toe-off).
  function frameAt(f, t) {
    var best = 0;
    for (var i = 0; i < f.t.length; i++) { if (Math.abs(f.t[i] - t) < Math.abs(f.t[best] - t)) { best = i; } }
    return best;
  }
  function drawFigure() {
    var run = state.run, canvas = $("figure"), ctx = canvas.getContext("2d");
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (!run || !run.figure) { return; }
    var f = run.figure, i = Math.min(state.frame, f.t.length - 1), b = figureBox(f);
    var scale = Math.min(canvas.width / (b.x1 - b.x0), canvas.height / (b.y1 - b.y0));
    var tr = function (q) { return [(q[0] - b.x0) * scale, canvas.height - (q[1] - b.y0) * scale]; };
    tr.scale = scale;
    ctx.strokeStyle = "#999"; ctx.lineWidth = 1;
    var g = tr([b.x0, f.plate_top_y[i]]);
    ctx.beginPath(); ctx.moveTo(0, g[1]); ctx.lineTo(canvas.width, g[1]); ctx.stroke();
    if (state.pin && state.pin.figure) {
      var pf = state.pin.figure;
      drawPose(ctx, pf, frameAt(pf, f.t[i]), tr, "#bbb", 3);
    }
    drawPose(ctx, f, i, tr, "#222", 3);
    var grf = f.grf.slice(3 * i, 3 * i + 3);
    if (grf[2] !== null && grf[1] > 1) {
      var base = tr([grf[2], f.plate_top_y[i]]), len = 0.4 * scale / f.weight_n;
      ctx.strokeStyle = COLORS.measured; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(base[0], base[1]); ctx.lineTo(base[0] + grf[0] * len, base[1] - grf[1] * len); ctx.stroke();
    }
    $("time").textContent = (f.t[i] >= 0 ? "+" : "") + f.t[i].toFixed(3) + " s";
    $("scrub").value = String(i);
  }
  function setFrame(i) {
    var f = state.run && state.run.figure;
    if (!f) { return; }
    state.frame = Math.max(0, Math.min(f.t.length - 1, i));
    drawFigure();
  }
  function play() {
    var f = state.run && state.run.figure;
    if (!f) { return; }
    state.playing = !state.playing;
    $("play").textContent = state.playing ? "Pause" : "Play";
    if (!state.playing) { clearTimeout(state.timer); return; }
    if (state.frame >= f.t.length - 1) { state.frame = 0; }
    (function tick() {
      if (!state.playing) { return; }
      var g = state.run.figure;
      if (state.frame >= g.t.length - 1) { play(); return; }
      var dt = (g.t[state.frame + 1] - g.t[state.frame]) * 4000; // a quarter of real speed
      setFrame(state.frame + 1);
      state.timer = setTimeout(tick, Math.max(4, dt));
    })();
  }

  // ---- charts ---------------------------------------------------------------------------
  function niceStep(span) {
    var raw = span / 5, p = Math.pow(10, Math.floor(Math.log10(raw))), m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }
  // series: {x, y, color, label, dash, alpha}; hlines: {y, color, label}.
  function chart(canvas, title, unit, series, hlines) {
    var ctx = canvas.getContext("2d"), W = canvas.width, H = canvas.height;
    var L = 56, R = 10, T = 22, B = 26;
    ctx.clearRect(0, 0, W, H);
    var x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    series.forEach(function (s) {
      for (var k = 0; k < s.x.length; k++) {
        if (s.y[k] === null || !isFinite(s.y[k])) { continue; }
        x0 = Math.min(x0, s.x[k]); x1 = Math.max(x1, s.x[k]);
        y0 = Math.min(y0, s.y[k]); y1 = Math.max(y1, s.y[k]);
      }
    });
    (hlines || []).forEach(function (h) { y0 = Math.min(y0, h.y); y1 = Math.max(y1, h.y); });
    if (!isFinite(x0)) { return; }
    if (y1 - y0 < 1e-9) { y0 -= 1; y1 += 1; }
    var pad = 0.05 * (y1 - y0); y0 -= pad; y1 += pad;
    var X = function (x) { return L + (x - x0) / (x1 - x0 || 1) * (W - L - R); };
    var Y = function (y) { return T + (y1 - y) / (y1 - y0) * (H - T - B); };
    ctx.font = "12px system-ui, sans-serif"; ctx.fillStyle = "#222"; ctx.textAlign = "left";
    ctx.fillText(title + (unit ? " (" + unit + ")" : ""), L, 14);
    ctx.strokeStyle = "#eee"; ctx.fillStyle = "#666"; ctx.lineWidth = 1; ctx.textAlign = "right";
    var step = niceStep(y1 - y0);
    for (var v = Math.ceil(y0 / step) * step; v <= y1; v += step) {
      ctx.beginPath(); ctx.moveTo(L, Y(v)); ctx.lineTo(W - R, Y(v)); ctx.stroke();
      ctx.fillText(String(+v.toPrecision(4)), L - 4, Y(v) + 4);
    }
    ctx.textAlign = "center";
    var xs = niceStep(x1 - x0);
    for (var u = Math.ceil(x0 / xs) * xs; u <= x1; u += xs) {
      ctx.fillText(String(+u.toPrecision(3)), X(u), H - 8);
    }
    if (x0 <= 0 && x1 >= 0) {
      ctx.strokeStyle = "#bbb"; ctx.setLineDash([2, 3]);
      ctx.beginPath(); ctx.moveTo(X(0), T); ctx.lineTo(X(0), H - B); ctx.stroke(); ctx.setLineDash([]);
    }
    (hlines || []).forEach(function (h) {
      ctx.strokeStyle = h.color; ctx.setLineDash([6, 4]);
      ctx.beginPath(); ctx.moveTo(L, Y(h.y)); ctx.lineTo(W - R, Y(h.y)); ctx.stroke(); ctx.setLineDash([]);
    });
    var lx = W - R;
    series.slice().reverse().forEach(function (s) {
      ctx.globalAlpha = s.alpha || 1; ctx.strokeStyle = s.color; ctx.lineWidth = s.alpha ? 1.5 : 2;
      ctx.setLineDash(s.dash || []);
      ctx.beginPath();
      var pen = false;
      for (var k = 0; k < s.x.length; k++) {
        if (s.y[k] === null || !isFinite(s.y[k])) { pen = false; continue; }
        if (pen) { ctx.lineTo(X(s.x[k]), Y(s.y[k])); } else { ctx.moveTo(X(s.x[k]), Y(s.y[k])); pen = true; }
      }
      ctx.stroke(); ctx.setLineDash([]); ctx.globalAlpha = 1;
    });
    ctx.textAlign = "right";
    series.filter(function (s) { return s.label; }).forEach(function (s) {
      ctx.fillStyle = s.color; ctx.fillText(s.label, lx, 14); lx -= ctx.measureText(s.label).width + 12;
    });
  }
  function column(run, name) {
    var k = run.record.columns.indexOf(name);
    return run.record.rows.map(function (r) { return r[k]; });
  }
  function timeFromToeOff(run) {
    var t = column(run, "t"), t0 = run.toe_off_time_s === null ? 0 : run.toe_off_time_s;
    return t.map(function (v) { return v - t0; });
  }
  function seriesOf(run, name, label, color, factor, faded) {
    var y = column(run, name).map(function (v) { return v === null ? null : v * factor; });
    return { x: timeFromToeOff(run), y: y, color: faded ? "#999" : color, label: faded ? "" : label, dash: faded ? [5, 4] : null, alpha: faded ? 0.8 : 0 };
  }
  function jointChart(id, title, unit, suffix, factor) {
    var runs = [[state.run, false]];
    if (state.pin) { runs.push([state.pin, true]); }
    var series = [];
    runs.forEach(function (rp) {
      JOINTS.forEach(function (j) { series.push(seriesOf(rp[0], j + "_" + suffix, j, COLORS[j], factor, rp[1])); });
    });
    chart($(id), title, unit, series, []);
  }
  function drawCharts() {
    var run = state.run, deg = 180 / Math.PI;
    var grf = [seriesOf(run, "grf_y", "simulated", COLORS.grf, 1, false)];
    if (state.pin) { grf.push(seriesOf(state.pin, "grf_y", "", COLORS.grf, 1, true)); }
    if (run.measured_grf) {
      grf.push({ x: run.measured_grf.map(function (p) { return p[0]; }), y: run.measured_grf.map(function (p) { return p[1]; }), color: COLORS.measured, label: "measured", alpha: 0 });
    }
    var peak = run.summary_rows.find(function (r) { return r.label === "peak vertical GRF"; });
    var hl = peak && peak.measured !== null ? [{ y: peak.measured, color: COLORS.measured }] : [];
    chart($("chart-grf"), "Vertical GRF" + (hl.length ? " (dashed: the athlete's peak)" : ""), "N", grf, hl);
    jointChart("chart-angle", "Joint angles", "deg", "angle", deg);
    jointChart("chart-omega", "Angular velocities", "deg/s", "omega", deg);
    jointChart("chart-torque", "Joint torques", "N m", "torque", 1);
    jointChart("chart-power", "Joint powers", "W", "power", 1);
  }

  // ---- summary --------------------------------------------------------------------------
  function fmt(v, d) { return v === null || v === undefined ? "–" : v.toFixed(d); }
  function drawSummary() {
    var run = state.run, tbody = document.querySelector("#summary tbody");
    tbody.textContent = "";
    $("measured-head").textContent = run.measured_label;
    $("pinned-head").hidden = !state.pin;
    run.summary_rows.forEach(function (r, k) {
      var tr = document.createElement("tr");
      var cells = [r.label, fmt(r.simulated, r.decimals)];
      if (state.pin) { var p = state.pin.summary_rows[k]; cells.push(p ? fmt(p.simulated, p.decimals) : "–"); }
      cells.push(fmt(r.measured, r.decimals), r.unit);
      cells.forEach(function (c) { var td = document.createElement("td"); td.textContent = c; tr.appendChild(td); });
      tbody.appendChild(tr);
    });
    var h = $("jump-height");
    h.dataset.m = run.jump_height_m === null ? "" : String(run.jump_height_m);
    h.textContent = run.jump_height_m === null ? "no jump" : (100 * run.jump_height_m).toFixed(1) + " cm";
    $("outcome").textContent = run.outcome + (run.limit_violations.length ? " (limits broken: " + run.limit_violations.join(", ") + ")" : "");
  }
  function drawRun() {
    var f = state.run.figure;
    $("scrub").max = String(f ? f.t.length - 1 : 0);
    if (f) {
      state.frame = f.toe_off_frame === null ? Math.min(state.frame, f.t.length - 1) : f.toe_off_frame;
    }
    drawSummary();
    drawFigure();
    drawCharts();
  }

  // ---- wiring ---------------------------------------------------------------------------
  $("scene").addEventListener("change", function () { selectScene($("scene").value); });
  $("model").addEventListener("change", function () { state.model = $("model").value; rerun(); });
  $("contact").addEventListener("change", function () { state.contact = $("contact").value; buildContactInputs(); rerun(); });
  $("reset").addEventListener("click", function () { selectScene(state.controls.name); });
  $("pin").addEventListener("click", function () { if (state.run) { state.pin = state.run; $("unpin").disabled = false; drawRun(); } });
  $("unpin").addEventListener("click", function () { state.pin = null; $("unpin").disabled = true; if (state.run) { drawRun(); } });
  $("play").addEventListener("click", play);
  $("step-back").addEventListener("click", function () { setFrame(state.frame - 1); });
  $("step-fwd").addEventListener("click", function () { setFrame(state.frame + 1); });
  $("scrub").addEventListener("input", function () { setFrame(Number($("scrub").value)); });
  $("match").addEventListener("click", function () { startSearch("match"); });
  $("optimize").addEventListener("click", function () { startSearch("optimize"); });
  $("cancel").addEventListener("click", function () { post("/api/job/cancel", {}).catch(function (e) { showError(e.message); }); });
  $("dl-ron").addEventListener("click", function () { download("/api/scene", "scene.ron"); });
  $("dl-csv").addEventListener("click", function () { download("/api/csv", "record.csv"); });
  $("dl-json").addEventListener("click", function () { download("/api/json", "summary.json"); });
  fetch("/api/scenes").then(function (r) { return r.json(); }).then(function (s) {
    state.scenes = s;
    var sel = $("scene");
    s.scenes.forEach(function (c) {
      var o = document.createElement("option");
      o.value = c.name;
      o.textContent = c.name + " (" + c.title + ")";
      sel.appendChild(o);
    });
    selectScene(s.default);
  }).catch(function (e) { showError("cannot load the scenes: " + e.message); });
})();
