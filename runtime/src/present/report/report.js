(function () {
  "use strict";
  var NS = "http://www.w3.org/2000/svg";
  var svg = document.getElementById("posture");
  if (!svg) { return; }
  var slider = document.getElementById("time-slider");
  var play = document.getElementById("play");
  var readout = document.getElementById("current-time");
  var speed = document.getElementById("speed");
  var SIZE = 480, PAD = 24;
  var data = null, poses = [], n = 0, cursors = [], frame = 0;
  var scale = 1, ox = 0, oy = 0;
  var spine = null, dots = [], headCircle = null, headDot = null, label = null;

  function px(q) { return [ox + q[0] * scale, oy - q[1] * scale]; }
  function points(list) { return list.map(function (q) { var p = px(q); return p[0].toFixed(2) + "," + p[1].toFixed(2); }).join(" "); }
  function el(name, attrs) {
    var e = document.createElementNS(NS, name);
    for (var k in attrs) { e.setAttribute(k, attrs[k]); }
    svg.appendChild(e);
    return e;
  }

  // Draw the run `d` (its frames' positions) into the posture picture and take the plots'
  // cursors now on the page; called again for a new run (the explorer), it keeps the frame.
  function load(d) {
    data = d;
    n = data.t_ms.length;
    cursors = Array.prototype.slice.call(document.querySelectorAll("line.cursor"));
    while (svg.firstChild) { svg.removeChild(svg.firstChild); }
    // The positions come from the run's channels (the top of every link and the head CG);
    // the page repeats no kinematics.
    poses = data.pivots_m.map(function (pts, k) {
      return { pivots: pts, head: data.head_cg_m ? data.head_cg_m[k] : null };
    });
    // One scale for x and y over every frame, so the picture is not distorted.
    var xmin = Infinity, xmax = -Infinity, ymin = Infinity, ymax = -Infinity;
    function extend(x, y) { xmin = Math.min(xmin, x); xmax = Math.max(xmax, x); ymin = Math.min(ymin, y); ymax = Math.max(ymax, y); }
    poses.forEach(function (p) {
      p.pivots.forEach(function (q) { extend(q[0], q[1]); });
      if (p.head) { var r = data.head_radius; extend(p.head[0] - r, p.head[1] - r); extend(p.head[0] + r, p.head[1] + r); }
    });
    if (data.x_hr !== null) { extend(data.x_hr, ymin); }
    scale = (SIZE - 2 * PAD) / Math.max(xmax - xmin, ymax - ymin);
    ox = PAD + ((SIZE - 2 * PAD) - (xmax - xmin) * scale) / 2 - xmin * scale;
    oy = SIZE - PAD - ((SIZE - 2 * PAD) - (ymax - ymin) * scale) / 2 + ymin * scale;

    // A 10 cm scale bar and the axes' directions.
    el("line", { x1: PAD, y1: SIZE - 10, x2: PAD + 0.1 * scale, y2: SIZE - 10, stroke: "#444", "stroke-width": 2 });
    el("text", { x: PAD + 0.1 * scale + 6, y: SIZE - 6, "font-size": 12, fill: "#444" }).textContent = "10 cm";
    if (data.x_hr !== null) {
      var hx = px([data.x_hr, 0])[0];
      el("line", { id: "hr-plane", x1: hx, y1: 0, x2: hx, y2: SIZE, stroke: "#555", "stroke-width": 3, "stroke-dasharray": "8 5" });
    }
    var first = poses[0];
    el("polyline", { points: points(first.pivots), fill: "none", stroke: "#bbb", "stroke-width": 3 });
    if (first.head) { var c0 = px(first.head); el("circle", { cx: c0[0], cy: c0[1], r: data.head_radius * scale, fill: "none", stroke: "#ccc", "stroke-width": 1.5 }); }
    if (first.head) {
      el("polyline", { id: "head-path", points: points(poses.map(function (p) { return p.head; })), fill: "none", stroke: "#1f77b4", "stroke-width": 1, "stroke-dasharray": "2 3" });
    }
    headCircle = first.head ? el("circle", { id: "head", r: data.head_radius * scale, fill: "rgba(31,119,180,0.12)", stroke: "#1f77b4", "stroke-width": 2 }) : null;
    spine = el("polyline", { id: "spine", fill: "none", stroke: "#d62728", "stroke-width": 4, "stroke-linejoin": "round" });
    dots = first.pivots.map(function () { return el("circle", { r: 4, fill: "#222" }); });
    headDot = first.head ? el("circle", { r: 3, fill: "#1f77b4" }) : null;
    label = el("text", { x: SIZE - PAD, y: PAD, "text-anchor": "end", "font-size": 16, fill: "#222" });
    slider.max = String(n - 1);
    show(frame);
  }

  function show(k) {
    frame = Math.max(0, Math.min(n - 1, k));
    var p = poses[frame], t = data.t_ms[frame];
    spine.setAttribute("points", points(p.pivots));
    p.pivots.forEach(function (q, i) { var s = px(q); dots[i].setAttribute("cx", s[0]); dots[i].setAttribute("cy", s[1]); });
    if (p.head) {
      var c = px(p.head);
      headCircle.setAttribute("cx", c[0]); headCircle.setAttribute("cy", c[1]);
      headDot.setAttribute("cx", c[0]); headDot.setAttribute("cy", c[1]);
    }
    label.textContent = "t = " + t.toFixed(1) + " ms";
    readout.textContent = t.toFixed(1);
    slider.value = String(frame);
    cursors.forEach(function (line) {
      var x0 = +line.dataset.x0, x1 = +line.dataset.x1, t0 = +line.dataset.t0, t1 = +line.dataset.t1;
      var x = x0 + (t - t0) / (t1 - t0) * (x1 - x0);
      line.setAttribute("x1", x.toFixed(2)); line.setAttribute("x2", x.toFixed(2));
    });
  }
  slider.addEventListener("input", function () { stop(); if (data) { show(parseInt(slider.value, 10)); } });

  var playing = false, last = null, tNow = 0;
  function tick(now) {
    if (!playing) { return; }
    if (last !== null) { tNow += (now - last) * parseFloat(speed.value); }
    last = now;
    var k = 0;
    while (k + 1 < n && data.t_ms[k + 1] <= tNow) { k++; }
    show(k);
    if (k >= n - 1) { stop(); return; }
    requestAnimationFrame(tick);
  }
  function start() {
    if (!data) { return; }
    if (frame >= n - 1) { frame = 0; }
    tNow = data.t_ms[frame]; last = null; playing = true;
    play.textContent = "Pause";
    requestAnimationFrame(tick);
  }
  function stop() { playing = false; play.textContent = "Play"; }
  play.addEventListener("click", function () { if (playing) { stop(); } else { start(); } });

  // The explorer draws each run it is answered with through this.
  window.whiplashPosture = { load: load };

  var embedded = document.getElementById("animation-data");
  if (!embedded) { return; }
  load(JSON.parse(embedded.textContent));
  show(0);

  if (location.hash === "#test") {
    var result = { frames: n, cursors: cursors.length };
    var cursorX = function () { return cursors.map(function (c) { return +c.getAttribute("x1"); }); };
    result.before = { time: readout.textContent, slider: slider.value, cursor_x: cursorX(), spine: spine.getAttribute("points") };
    slider.value = String(Math.floor((n - 1) / 2));
    slider.dispatchEvent(new Event("input", { bubbles: true }));
    result.after = { time: readout.textContent, slider: slider.value, cursor_x: cursorX(), spine: spine.getAttribute("points") };
    slider.value = "0";
    slider.dispatchEvent(new Event("input", { bubbles: true }));
    speed.value = "1";
    play.click();
    result.play_label = play.textContent;
    // Look every 50 ms until play has moved the time (the first animation frame can come late
    // on a loaded machine), for at most 3 s of the browser's time.
    var looked = 0;
    (function look() {
      if (readout.textContent === result.before.time && looked < 3000) {
        looked += 50;
        setTimeout(look, 50);
        return;
      }
      result.played = { time: readout.textContent, label: play.textContent, after_ms: looked };
      if (playing) { play.click(); }
      result.errors = window.__errors.slice();
      var pre = document.createElement("pre");
      pre.id = "test-result";
      pre.textContent = JSON.stringify(result);
      document.body.appendChild(pre);
    })();
  }
})();
