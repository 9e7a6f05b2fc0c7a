#include "scene_3d_script.hpp"

namespace amflat {

// A perspective camera orbiting the middle of the world bounds: yaw about z, pitch above the
// horizon, distance (wheel); drawn back to front is not needed, everything is lines.
const char* scene_3d_script() {
  return R"js((function () {
  var canvas = document.getElementById('amflat-3d');
  if (!canvas) return;
  function fail(e) { canvas.setAttribute('data-error', String(e && e.stack ? e.stack : e)); }
  try {
    var D = AMFLAT_3D, F = D.frames, ctx = canvas.getContext('2d');
    var slider = document.getElementById('amflat-3d-slider');
    var button = document.getElementById('amflat-3d-play');
    var label = document.getElementById('amflat-3d-time');
    var lo = D.bounds.min, hi = D.bounds.max;
    // The camera looks at what moves and what it passes (the paths, the task points, the
    // obstacles within the bounds), not at the whole bounds, which may be far larger.
    var fmin = [Infinity, Infinity, Infinity], fmax = [-Infinity, -Infinity, -Infinity];
    function focus(p) {
      for (var a = 0; a < 3; ++a) { fmin[a] = Math.min(fmin[a], p[a]); fmax[a] = Math.max(fmax[a], p[a]); }
    }
    function inside(p) { return [0, 1, 2].every(function (a) { return p[a] >= lo[a] && p[a] <= hi[a]; }); }
    F.base_p.forEach(focus);
    F.tool.forEach(focus);
    D.task_points.forEach(function (t) { focus(t.p); });
    D.obstacles.forEach(function (o) {
      o.lines.forEach(function (l) {
        for (var i = 0; i + 2 < l.length; i += 3) { var p = [l[i], l[i + 1], l[i + 2]]; if (inside(p)) focus(p); }
      });
    });
    var centre = [0, 1, 2].map(function (a) { return 0.5 * (fmin[a] + fmax[a]); });
    var size = Math.max(1, Math.sqrt([0, 1, 2].reduce(function (s, a) { return s + (fmax[a] - fmin[a]) * (fmax[a] - fmin[a]); }, 0)));
    var cam = {yaw: -2.0, pitch: 0.45, dist: 1.5 * size};
    var frame = 0, playing = false, last = null;
    var palette = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#000000'];

    function basis() {
      var cy = Math.cos(cam.yaw), sy = Math.sin(cam.yaw), cp = Math.cos(cam.pitch), sp = Math.sin(cam.pitch);
      var eye = [cp * cy, cp * sy, sp];            // towards the camera
      var right = [-sy, cy, 0];
      var up = [-sp * cy, -sp * sy, cp];           // eye x right
      return {eye: eye, right: right, up: up};
    }
    var B = basis();
    function focal() { return 0.5 * canvas.height / Math.tan(0.35); }
    // Screen position and depth of a point in W; null behind the camera.
    function project(p) {
      var d = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
      var depth = cam.dist - (d[0] * B.eye[0] + d[1] * B.eye[1] + d[2] * B.eye[2]);
      if (depth < 0.05 * size) return null;
      var f = focal() / depth;
      return [0.5 * canvas.width + f * (d[0] * B.right[0] + d[1] * B.right[1] + d[2] * B.right[2]),
              0.5 * canvas.height - f * (d[0] * B.up[0] + d[1] * B.up[1] + d[2] * B.up[2]), depth];
    }
    // A flat [x, y, z, x, y, z, ...] polyline.
    function polyline(flat, style, width, dash) {
      ctx.strokeStyle = style; ctx.lineWidth = width; ctx.setLineDash(dash || []);
      ctx.beginPath();
      var open = false;
      for (var i = 0; i + 2 < flat.length; i += 3) {
        var s = project([flat[i], flat[i + 1], flat[i + 2]]);
        if (!s) { open = false; continue; }
        if (open) ctx.lineTo(s[0], s[1]); else ctx.moveTo(s[0], s[1]);
        open = true;
      }
      ctx.stroke();
    }
    function path(points, style, width, dash) {
      var flat = [];
      points.forEach(function (p) { flat.push(p[0], p[1], p[2]); });
      polyline(flat, style, width, dash);
    }
    function dot(p, r, style) {
      var s = project(p);
      if (!s) return null;
      ctx.fillStyle = style; ctx.beginPath(); ctx.arc(s[0], s[1], r, 0, 2 * Math.PI); ctx.fill();
      return s;
    }
    function boundsBox() {
      var c = function (i) { return [(i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1], (i & 4) ? hi[2] : lo[2]]; };
      var edges = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]];
      edges.forEach(function (e) { path([c(e[0]), c(e[1])], '#555555', 1, [6, 4]); });
    }
    function robot(i) {
      var p = F.base_p[i], R = F.base_R[i], lines = D.base_lines;
      lines.forEach(function (line) {
        var w = [];
        for (var k = 0; k + 2 < line.length; k += 3) {
          var x = line[k], y = line[k + 1], z = line[k + 2];
          w.push(p[0] + R[0] * x + R[1] * y + R[2] * z, p[1] + R[3] * x + R[4] * y + R[5] * z,
                 p[2] + R[6] * x + R[7] * y + R[8] * z);
        }
        polyline(w, '#0072B2', 1.5);
      });
      ctx.lineCap = 'round';
      F.links[i].forEach(function (l, j) {
        var a = project([l[0], l[1], l[2]]), b = project([l[3], l[4], l[5]]);
        if (!a || !b) return;
        var width = Math.max(1.5, 2 * D.link_radius[j] * focal() / (0.5 * (a[2] + b[2])));
        ctx.strokeStyle = 'rgba(0, 114, 178, 0.8)'; ctx.lineWidth = width; ctx.setLineDash([]);
        ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
      });
      ctx.lineCap = 'butt';
      if (F.tool.length) dot(F.tool[i], 4, '#D55E00');
    }
    function draw() {
      B = basis();
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.fillStyle = '#ffffff'; ctx.fillRect(0, 0, canvas.width, canvas.height);
      boundsBox();
      D.obstacles.forEach(function (o) { o.lines.forEach(function (l) { polyline(l, 'rgba(64, 64, 64, 0.55)', 1); }); });
      path(F.base_p, '#333333', 1.5, [5, 3]);
      if (F.tool.length) path(F.tool, '#D55E00', 1.5);
      ctx.font = '12px sans-serif';
      D.task_points.forEach(function (t, k) {
        var s = dot(t.p, 4, palette[k % palette.length]);
        if (s) ctx.fillText(t.label, s[0] + 6, s[1] - 6);
        if (t.tool.length) dot(t.tool, 2.5, palette[k % palette.length]);
      });
      robot(frame);
      ctx.fillStyle = '#111111'; ctx.font = 'bold 14px sans-serif';
      ctx.fillText(D.name + ': t = ' + F.t[frame].toFixed(2) + ' s', 12, 22);
    }
    function show(i) {
      frame = Math.max(0, Math.min(F.t.length - 1, i));
      slider.value = String(frame);
      label.textContent = 't = ' + F.t[frame].toFixed(2) + ' s';
      canvas.setAttribute('data-frame', String(frame));
      canvas.setAttribute('data-t', String(F.t[frame]));
      canvas.setAttribute('data-base-position', F.base_p[frame].join(' '));
      draw();
    }
    // The frame nearest to time t.
    function frameAt(t) {
      var best = 0;
      for (var i = 1; i < F.t.length; ++i) if (Math.abs(F.t[i] - t) < Math.abs(F.t[best] - t)) best = i;
      return best;
    }
    function tick(now) {
      try {
        if (!playing) return;
        if (last !== null) {
          var t = F.t[frame] + (now - last) / 1000;
          if (t >= F.t[F.t.length - 1]) { show(F.t.length - 1); setPlaying(false); return; }
          show(frameAt(t));
          // Keep the time between frames: the next step starts from the frame's own time.
          last = now - 1000 * (t - F.t[frame]);
        } else {
          last = now;
        }
        window.requestAnimationFrame(tick);
      } catch (e) { fail(e); }
    }
    function setPlaying(on) {
      playing = on; last = null;
      button.textContent = on ? 'pause' : 'play';
      if (on) window.requestAnimationFrame(tick);
    }
    slider.addEventListener('input', function () { try { show(parseInt(slider.value, 10)); } catch (e) { fail(e); } });
    button.addEventListener('click', function () {
      try {
        if (!playing && frame === F.t.length - 1) show(0);
        setPlaying(!playing);
      } catch (e) { fail(e); }
    });
    var drag = null;
    canvas.addEventListener('pointerdown', function (e) { drag = [e.clientX, e.clientY]; canvas.style.cursor = 'grabbing'; });
    window.addEventListener('pointerup', function () { drag = null; canvas.style.cursor = 'grab'; });
    window.addEventListener('pointermove', function (e) {
      if (!drag) return;
      try {
        cam.yaw -= 0.01 * (e.clientX - drag[0]);
        cam.pitch = Math.max(-1.5, Math.min(1.5, cam.pitch + 0.01 * (e.clientY - drag[1])));
        drag = [e.clientX, e.clientY];
        draw();
      } catch (err) { fail(err); }
    });
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      try {
        cam.dist = Math.max(0.1 * size, Math.min(10 * size, cam.dist * Math.exp(0.001 * e.deltaY)));
        draw();
      } catch (err) { fail(err); }
    }, {passive: false});
    var m = /[#&]t=([-+0-9.eE]+)/.exec(window.location.hash);
    show(m ? frameAt(parseFloat(m[1])) : 0);
  } catch (e) { fail(e); }
})();
)js";
}

}  // namespace amflat
