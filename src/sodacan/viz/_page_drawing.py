"""The viewer page's script for a model that draws itself (``meta.kind == "drawing"``).

Inserted into the page's script (:mod:`._page`), where it shares the camera, the projection,
the controls and the plot with the can's drawing.  It draws the primitives of
:mod:`sodacan.viz._drawing_view` and knows nothing of the body: the ground (the whole
run's, or a patch around a followed body, its grid fixed to the ground so that the motion
shows), the tracks up to now, the circles (with their spokes: spoke 0 in the accent
colour), the polylines and the markers, sorted far to near, and a top view with the tracks
and the body seen from above.  Between frames every point is interpolated linearly.
"""

DRAWING_SCRIPT = r"""
  // ---------------------------------------------------------------- a model's own drawing (meta.kind "drawing")
  var DR = D.drawing || { circles: [], lines: [], markers: [], tracks: [] };
  var homeFollow = null, homeGround = null;
  function drawingSetup() {
    follow.checked = !!M.follow;
    follow.parentNode.lastChild.textContent = " follow";
    view.setAttribute("aria-label", "3D view of the run on the ground");
    plot.setAttribute("aria-label", (SER ? SER.name : "") + "(t); click to seek");
    var F0 = D.focus.slice(0, 3);
    homeGround = { yaw: home.yaw, pitch: home.pitch, dist: 2.9 * Math.max(tb.half, M.top),
                   target: [tb.cx, tb.cy, 0.4 * M.top] };
    homeFollow = { yaw: home.yaw, pitch: home.pitch, dist: 2.6 * M.size, target: F0 };
    home = follow.checked ? homeFollow : homeGround;
    cam.yaw = home.yaw; cam.pitch = home.pitch; cam.dist = home.dist; cam.target = home.target.slice();
    zoomLo = 0.5 * M.size; zoomHi = 40 * Math.max(M.size, tb.half);
  }
  function drawingLegend(el, item) {   // (runs before DR is set)
    var dr = D.drawing;
    el.style.maxWidth = "58%"; el.style.lineHeight = "1.6";
    dr.tracks.concat(dr.circles, dr.lines).forEach(function (q) {
      if (!q.label) return;
      if (q.dashed) item("dash", "border-top-color:" + q.color, q.label);
      else item("", "background:" + q.color, q.label);
    });
    dr.markers.forEach(function (q) { if (q.label) item("dot", "background:" + q.color, q.label); });
    if (M.note) {
      var n = document.createElement("div"); n.id = "note"; n.style.color = "#c92a2a"; n.textContent = M.note;
      el.appendChild(n);
    }
  }
  function pointsAt(arr, k, i, f) {    // the k points of frame i (+ f towards frame i + 1)
    var out = [], a = 3 * k * i, b = f > 0 ? a + 3 * k : a;
    for (var j = 0; j < k; j++) {
      var p = a + 3 * j, q = b + 3 * j;
      out.push([arr[p] + f * (arr[q] - arr[p]), arr[p + 1] + f * (arr[q + 1] - arr[p + 1]),
                arr[p + 2] + f * (arr[q + 2] - arr[p + 2])]);
    }
    return out;
  }
  function groundAt(arr, i, f) {
    var a = 2 * i, b = f > 0 ? a + 2 : a;
    return [arr[a] + f * (arr[b] - arr[a]), arr[a + 1] + f * (arr[b + 1] - arr[a + 1])];
  }
  function depthOf(pts) {
    var z = 0;
    pts.forEach(function (q) { z += dot(sub(q, eye), fwd); });
    return z / Math.max(1, pts.length);
  }
  function strokeChain(pts, color, width, dashed, closed) {
    ctx.beginPath();
    var started = false;
    for (var k = 0; k < pts.length; k++) {
      var q = proj(pts[k]);
      if (!q) { started = false; continue; }
      if (started) ctx.lineTo(q[0], q[1]); else { ctx.moveTo(q[0], q[1]); started = true; }
    }
    if (closed && started) ctx.closePath();
    if (dashed) ctx.setLineDash([6, 4]);
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.lineJoin = "round"; ctx.lineCap = "round"; ctx.stroke();
    ctx.setLineDash([]); ctx.lineCap = "butt";
  }
  function circlePoints(C, U, V, n) {
    var out = [];
    for (var k = 0; k < n; k++) {
      var a = 2 * Math.PI * k / n;
      out.push(add(C, add(scl(U, Math.cos(a)), scl(V, Math.sin(a)))));
    }
    return out;
  }
  // the part in front of the camera's near plane (a ground larger than the camera's distance reaches behind it)
  function nearDepth() { return 1e-3 * cam.dist; }
  function clipPolygon(pts) {
    var out = [], zn = nearDepth();
    for (var k = 0; k < pts.length; k++) {
      var a = pts[k], b = pts[(k + 1) % pts.length], za = depthOf([a]) - zn, zb = depthOf([b]) - zn;
      if (za >= 0) out.push(a);
      if ((za >= 0) !== (zb >= 0)) out.push(add(a, scl(sub(b, a), za / (za - zb))));
    }
    return out;
  }
  function clipSegment(a, b) {
    var zn = nearDepth(), za = depthOf([a]) - zn, zb = depthOf([b]) - zn;
    if (za < 0 && zb < 0) return null;
    if (za < 0) a = add(a, scl(sub(b, a), za / (za - zb)));
    else if (zb < 0) b = add(a, scl(sub(b, a), za / (za - zb)));
    return [a, b];
  }
  function drawGround(cx, cy, h, st) {
    var corners = clipPolygon([[cx - h, cy - h, 0], [cx + h, cy - h, 0], [cx + h, cy + h, 0], [cx - h, cy + h, 0]]);
    if (corners.length > 2 && poly(corners.map(proj))) { ctx.fillStyle = COL.table; ctx.fill(); }
    ctx.beginPath();
    function line(a, b) { var c = clipSegment(a, b); if (c) seg(proj(c[0]), proj(c[1])); }
    for (var x = Math.ceil((cx - h) / st) * st; x <= cx + h + 1e-12; x += st) line([x, cy - h, 0], [x, cy + h, 0]);
    for (var y = Math.ceil((cy - h) / st) * st; y <= cy + h + 1e-12; y += st) line([cx - h, y, 0], [cx + h, y, 0]);
    ctx.strokeStyle = COL.grid; ctx.lineWidth = 1; ctx.stroke();
  }
  function drawDrawing(t) {
    var L = locate(t), i = L[0], f = L[1], F = vec(D.focus, i, f);
    if (follow.checked) { cam.target[0] = F[0]; cam.target[1] = F[1]; }
    setupCamera();
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = COL.bg; ctx.fillRect(0, 0, W, H);
    if (follow.checked) drawGround(F[0], F[1], M.local.half, M.local.step);
    else drawGround(tb.cx, tb.cy, tb.half, tb.step);
    DR.tracks.forEach(function (r) { trail(r.p, 2, 0, i, f, groundAt(r.p, i, f), r.color, r.width); });
    var items = [];
    DR.circles.forEach(function (c) {
      var C = vec(c.c, i, f), U = vec(c.u, i, f), V = vec(c.v, i, f), rim = circlePoints(C, U, V, NRIM);
      items.push({ z: depthOf(rim), draw: function () {
        var n = Math.max(0, c.spokes | 0);
        for (var k = n - 1; k >= 0; k--) {
          var a = 2 * Math.PI * k / n, end = add(C, add(scl(U, Math.cos(a)), scl(V, Math.sin(a))));
          ctx.globalAlpha = k ? 0.45 : 1;
          strokeChain([C, end], k ? c.color : c.accent, k ? 1 : 1.8, false, false);
          ctx.globalAlpha = 1;
        }
        strokeChain(rim, c.color, c.width, false, true);
      } });
    });
    DR.lines.forEach(function (l) {
      var P = pointsAt(l.p, l.k, i, f);
      items.push({ z: depthOf(P), draw: function () { strokeChain(P, l.color, l.width, l.dashed, false); } });
    });
    items.sort(function (a, b) { return b.z - a.z; });   // far first
    items.forEach(function (it) { it.draw(); });
    var dots = [];
    DR.markers.forEach(function (m) {
      pointsAt(m.p, m.k, i, f).forEach(function (X, j) { dots.push({ X: X, m: m, tag: m.tags[j] || "", z: depthOf([X]) }); });
    });
    dots.sort(function (a, b) { return b.z - a.z; });
    ctx.font = "bold 11px system-ui, sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "bottom";
    dots.forEach(function (d) {
      var q = proj(d.X);
      dotAt(q, 0.55 * d.m.size, d.m.color, "#000", 1);
      if (q && d.tag) { ctx.fillStyle = COL.label; ctx.fillText(d.tag, q[0] + 6, q[1] - 4); }
    });
    drawTopDrawing(i, f, F);
    var val = SER ? SER.values[i] + f * ((f > 0 ? SER.values[i + 1] : SER.values[i]) - SER.values[i]) : 0;
    return { i: i, f: f, val: val, hud: SER ? SER.name + " = " + val.toFixed(2) + UNIT : "" };
  }
  function drawTopDrawing(i, f, F) {
    var h = tb.half, s = TW / (2 * h);
    function X(x) { return (x - tb.cx + h) * s; }
    function Y(y) { return TW - (y - tb.cy + h) * s; }
    tctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    tctx.clearRect(0, 0, TW, TW);
    tctx.strokeStyle = COL.grid; tctx.lineWidth = 1; tctx.beginPath();
    for (var x = Math.ceil((tb.cx - h) / tb.step) * tb.step; x <= tb.cx + h; x += tb.step) { tctx.moveTo(X(x), 0); tctx.lineTo(X(x), TW); }
    for (var y = Math.ceil((tb.cy - h) / tb.step) * tb.step; y <= tb.cy + h; y += tb.step) { tctx.moveTo(0, Y(y)); tctx.lineTo(TW, Y(y)); }
    tctx.stroke();
    function chain(pts, color, width, closed) {
      tctx.beginPath();
      pts.forEach(function (q, k) { if (k) tctx.lineTo(X(q[0]), Y(q[1])); else tctx.moveTo(X(q[0]), Y(q[1])); });
      if (closed) tctx.closePath();
      tctx.strokeStyle = color; tctx.lineWidth = width; tctx.stroke();
    }
    DR.tracks.forEach(function (r) {
      var pts = [];
      for (var k = 0; k <= i; k++) pts.push([r.p[2 * k], r.p[2 * k + 1]]);
      pts.push(groundAt(r.p, i, f));
      chain(pts, r.color, 1.2, false);
    });
    DR.circles.forEach(function (c) { chain(circlePoints(vec(c.c, i, f), vec(c.u, i, f), vec(c.v, i, f), 24), COL.edge, 1, true); });
    DR.lines.forEach(function (l) { if (!l.dashed) chain(pointsAt(l.p, l.k, i, f), l.color, 1, false); });
    tctx.beginPath(); tctx.arc(X(F[0]), Y(F[1]), 2.5, 0, 2 * Math.PI); tctx.fillStyle = COL.edge; tctx.fill();
  }
"""
