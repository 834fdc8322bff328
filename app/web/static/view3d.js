/* fmax job page, issue 16: the 3D view of a shoulder impact (three.js, vendored; no other host).
   Data: GET /api/v1/jobs/{id}/motion (app/services/motion.py). Frames: earth axes from the ship's
   initial CG, x forward, y to port, z up (three.js is told z is up); ship and floe attitudes are
   R = Rz(yaw) Ry(pitch) Rx(roll), three's Euler order 'ZYX'. Served from 'self' (the CSP forbids
   inline scripts). Without WebGL the page keeps the SVG plan and profile. */
import * as THREE from "./vendor/three/three.module.min.js";
import { OrbitControls } from "./vendor/three/OrbitControls.js";

const live = document.getElementById("view3d-live");
const section = document.getElementById("view3d-section");
const DEG = Math.PI / 180;

function webglAvailable() {
  try {
    const c = document.createElement("canvas");
    return !!(window.WebGLRenderingContext && (c.getContext("webgl2") || c.getContext("webgl")));
  } catch (e) { return false; }
}

function ringOf(section) {
  // port half-outline stern -> stem, mirrored: stern port, shoulder port, stem, shoulder stbd, stern stbd
  const p = section.points_m;
  const ring = p.slice(1).map(([x, y]) => [x, y]);
  for (let k = p.length - 2; k >= 1; k--) { ring.push([p[k][0], -p[k][1]]); }
  return ring.map(([x, y]) => new THREE.Vector3(x, y, section.z_m));
}

function hullMesh(hull) {
  const rings = hull.sections.map(ringOf);
  const pos = [];
  const tri = (a, b, c) => { pos.push(a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z); };
  for (let s = 0; s + 1 < rings.length; s++) {
    const lo = rings[s], hi = rings[s + 1], n = lo.length;
    for (let k = 0; k < n; k++) {
      const k2 = (k + 1) % n;
      tri(lo[k], lo[k2], hi[k2]);
      tri(lo[k], hi[k2], hi[k]);
    }
  }
  const cap = (ring, up) => {
    const c = new THREE.Vector3();
    ring.forEach((v) => c.add(v));
    c.divideScalar(ring.length);
    for (let k = 0; k < ring.length; k++) {
      const a = ring[k], b = ring[(k + 1) % ring.length];
      if (up) { tri(c, a, b); } else { tri(c, b, a); }
    }
  };
  cap(rings[0], false);
  cap(rings[rings.length - 1], true);
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
  g.computeVertexNormals();
  const group = new THREE.Group();
  const mat = new THREE.MeshStandardMaterial({ color: 0x8a9bb0, flatShading: true, side: THREE.DoubleSide, roughness: 0.7 });
  group.add(new THREE.Mesh(g, mat));
  group.add(new THREE.LineSegments(new THREE.EdgesGeometry(g, 20), new THREE.LineBasicMaterial({ color: 0x1f2d3d })));
  // the design waterline on the hull
  const wl = rings[Math.min(1, rings.length - 1)].slice();
  wl.push(wl[0]);
  group.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(wl), new THREE.LineBasicMaterial({ color: 0xb22222 })));
  return group;
}

function floeMesh(radius, thickness) {
  const g = new THREE.CylinderGeometry(radius, radius, thickness, 96, 1);
  g.rotateX(Math.PI / 2); // axis along z
  const group = new THREE.Group();
  group.add(new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color: 0xf4f8fb, roughness: 0.9 })));
  group.add(new THREE.LineSegments(new THREE.EdgesGeometry(g, 30), new THREE.LineBasicMaterial({ color: 0x5b8db8 })));
  return group;
}

function niceLength(m) {
  const p = Math.pow(10, Math.floor(Math.log10(m)));
  for (const f of [5, 2, 1]) { if (f * p <= m) { return f * p; } }
  return p;
}

function start(m) {
  const canvas = document.getElementById("view3d-canvas");
  const slider = document.getElementById("view3d-time");
  const playBtn = document.getElementById("view3d-play");
  const speedSel = document.getElementById("view3d-speed");
  const readout = document.getElementById("view3d-readout");
  const plot = document.getElementById("view3d-plot");
  const scaleEl = document.getElementById("view3d-scale");
  const n = m.time_s.length;
  const t = m.time_s, F = m.contact.force_mn;
  const fmax = m.fmax_mn || Math.max(...F) || 1;
  const L = m.hull.length_m;

  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xdfe9f3);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x6a7f95, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(-0.4 * L, 0.6 * L, 1.2 * L);
  scene.add(sun);

  const ship = hullMesh(m.hull);
  scene.add(ship);
  const floe = floeMesh(m.floe_radius_m, m.floe_thickness_m);
  scene.add(floe);
  const size = 4 * (L + 2 * m.floe_radius_m);
  const water = new THREE.Mesh(new THREE.PlaneGeometry(size, size),
    new THREE.MeshBasicMaterial({ color: 0x3a7bd5, transparent: true, opacity: 0.28, side: THREE.DoubleSide, depthWrite: false }));
  water.position.set(0.25 * L, 0, m.water_z_m);
  scene.add(water);
  const grid = new THREE.GridHelper(size, Math.round(size / niceLength(L / 5)), 0x6d8fb3, 0x9db5cf);
  grid.rotateX(Math.PI / 2);
  grid.position.set(0.25 * L, 0, m.water_z_m - 0.01);
  scene.add(grid);

  // contact track (earth) and the force arrow
  const trackPts = [];
  for (let i = 0; i < n; i++) {
    if (m.contact.x_m[i] !== null) { trackPts.push(new THREE.Vector3(m.contact.x_m[i], m.contact.y_m[i], m.contact.z_m[i])); }
  }
  if (trackPts.length > 1) {
    const tl = new THREE.Line(new THREE.BufferGeometry().setFromPoints(trackPts), new THREE.LineBasicMaterial({ color: 0xb22222, depthTest: false }));
    tl.renderOrder = 9;
    scene.add(tl);
  }
  const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 1, 0xd9822b, 1, 1);
  for (const o of [arrow.line, arrow.cone]) { o.material.depthTest = false; o.renderOrder = 10; }
  scene.add(arrow);
  const dot = new THREE.Mesh(new THREE.SphereGeometry(0.012 * L, 16, 12), new THREE.MeshBasicMaterial({ color: 0xb22222, depthTest: false }));
  dot.renderOrder = 11;
  scene.add(dot);
  const normalBody = new THREE.Vector3(...m.hull.plate_normal);

  // camera: from port, forward and above, looking at the bow and the floe
  const camera = new THREE.PerspectiveCamera(40, 1, 0.5, 20 * L);
  camera.up.set(0, 0, 1);
  const target0 = new THREE.Vector3((0.1 * L + m.floe.x_m[0]) / 2, (m.hull.impact_point_m[1] + m.floe.y_m[0]) / 2, m.water_z_m);
  const span = Math.max(L, 2 * m.floe_radius_m);
  const eye0 = target0.clone().add(new THREE.Vector3(1.15 * span, 1.0 * span, 0.9 * span));
  camera.position.copy(eye0);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(target0);
  controls.update();

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * renderer.getPixelRatio()) || canvas.height !== Math.round(h * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
    }
    const dpr = window.devicePixelRatio || 1;
    plot.width = Math.round(plot.clientWidth * dpr);
    plot.height = Math.round(plot.clientHeight * dpr);
  }

  function scaleBar() {
    const d = camera.position.distanceTo(controls.target);
    const pxPerM = canvas.clientHeight / (2 * d * Math.tan(camera.fov * DEG / 2));
    const len = niceLength(110 / pxPerM);
    scaleEl.querySelector("span").style.width = (len * pxPerM).toFixed(0) + "px";
    scaleEl.querySelector("em").textContent = len + " m (at the orbit centre)";
  }

  // force-time plot with the cursor (canvas)
  const tMin = t[0], tMax = t[n - 1];
  function drawPlot(i) {
    const ctx = plot.getContext("2d");
    const W = plot.width, H = plot.height, dpr = window.devicePixelRatio || 1;
    const l = 58 * dpr, r = 10 * dpr, top = 10 * dpr, b = 30 * dpr;
    ctx.clearRect(0, 0, W, H);
    ctx.font = (11 * dpr) + "px sans-serif";
    const X = (v) => l + (W - l - r) * (v - tMin) / Math.max(tMax - tMin, 1e-12);
    const fTop = fmax * 1.1;
    const Y = (v) => H - b - (H - b - top) * v / fTop;
    ctx.strokeStyle = "#d0d7de"; ctx.fillStyle = "#444"; ctx.lineWidth = dpr;
    const nt = 5;
    for (let k = 0; k <= nt; k++) {
      const tv = tMin + (tMax - tMin) * k / nt;
      ctx.beginPath(); ctx.moveTo(X(tv), top); ctx.lineTo(X(tv), H - b); ctx.stroke();
      ctx.fillText(tv.toFixed(2), X(tv) - 10 * dpr, H - b + 13 * dpr);
      const fv = fTop * k / nt;
      ctx.beginPath(); ctx.moveTo(l, Y(fv)); ctx.lineTo(W - r, Y(fv)); ctx.stroke();
      ctx.fillText(fv.toPrecision(2), 20 * dpr, Y(fv) + 4 * dpr);
    }
    ctx.fillText("time [s]", W / 2 - 20 * dpr, H - 4 * dpr);
    ctx.save(); ctx.translate(12 * dpr, H / 2 + 10 * dpr); ctx.rotate(-Math.PI / 2); ctx.fillText("F [MN]", 0, 0); ctx.restore();
    ctx.strokeStyle = "#1f5f99"; ctx.lineWidth = 1.5 * dpr;
    ctx.beginPath();
    for (let k = 0; k < n; k++) { if (k === 0) { ctx.moveTo(X(t[k]), Y(F[k])); } else { ctx.lineTo(X(t[k]), Y(F[k])); } }
    ctx.stroke();
    if (m.peak_index !== null) {
      ctx.fillStyle = "#b22222";
      ctx.beginPath(); ctx.arc(X(t[m.peak_index]), Y(F[m.peak_index]), 4 * dpr, 0, 2 * Math.PI); ctx.fill();
    }
    ctx.strokeStyle = "#d9822b"; ctx.lineWidth = 2 * dpr;
    ctx.beginPath(); ctx.moveTo(X(t[i]), top); ctx.lineTo(X(t[i]), H - b); ctx.stroke();
    plot.dataset.cursorT = String(t[i]);
    plot.dataset.cursorX = String(X(t[i]) / dpr);
  }

  let index = 0;
  function pose(i) {
    const s = m.ship, f = m.floe;
    ship.position.set(s.x_m[i], s.y_m[i], s.z_m[i]);
    ship.rotation.set(s.roll_deg[i] * DEG, s.pitch_deg[i] * DEG, s.yaw_deg[i] * DEG, "ZYX");
    floe.position.set(f.x_m[i], f.y_m[i], f.z_m[i]);
    floe.rotation.set(f.roll_deg[i] * DEG, f.pitch_deg[i] * DEG, f.yaw_deg[i] * DEG, "ZYX");
    ship.updateMatrixWorld();
    const c = m.contact;
    if (c.x_m[i] !== null && F[i] > 0) {
      const p = new THREE.Vector3(c.x_m[i], c.y_m[i], c.z_m[i]);
      const dir = normalBody.clone().applyQuaternion(ship.quaternion).normalize();
      const len = 0.25 * L * F[i] / fmax;
      arrow.position.copy(p);
      arrow.setDirection(dir);
      arrow.setLength(Math.max(len, 1e-3), Math.min(0.3 * len, 0.04 * L), Math.min(0.15 * len, 0.02 * L));
      arrow.visible = len > 1e-3;
      dot.position.copy(p);
      dot.visible = true;
    } else {
      arrow.visible = false;
      dot.visible = false;
    }
    readout.textContent = "t = " + t[i].toFixed(3) + " s, F = " + F[i].toFixed(3) + " MN (Fmax " + fmax.toFixed(3) +
      " MN at " + (m.time_of_max_s === null ? "-" : m.time_of_max_s.toFixed(3)) + " s); ship roll " +
      m.ship.roll_deg[i].toFixed(2) + "°, pitch " + m.ship.pitch_deg[i].toFixed(2) + "°, heave " + m.ship.z_m[i].toFixed(2) +
      " m; floe pitch " + m.floe.pitch_dof_deg[i].toFixed(2) + "°";
  }

  function draw() {
    resize();
    pose(index);
    scaleBar();
    renderer.render(scene, camera);
    drawPlot(index);
    live.dataset.index = String(index);
  }

  function setIndex(i) {
    index = Math.max(0, Math.min(n - 1, i));
    slider.value = String(index);
    draw();
  }

  slider.max = String(n - 1);
  slider.addEventListener("input", () => { stop(); setIndex(parseInt(slider.value, 10)); });
  controls.addEventListener("change", draw);
  window.addEventListener("resize", draw);
  document.getElementById("view3d-reset").addEventListener("click", () => {
    camera.position.copy(eye0); controls.target.copy(target0); controls.update(); draw();
  });
  document.getElementById("view3d-peak").addEventListener("click", () => {
    stop(); if (m.peak_index !== null) { setIndex(m.peak_index); }
  });

  // play: simulated time advances at `speed` x real time
  let playing = false, last = 0, simT = 0;
  function frame(now) {
    if (!playing) { return; }
    const dt = (now - last) / 1000;
    last = now;
    simT += dt * parseFloat(speedSel.value);
    if (simT >= tMax) { simT = tMax; playing = false; playBtn.textContent = "Play"; }
    let j = index;
    while (j + 1 < n && t[j + 1] <= simT) { j++; }
    setIndex(j);
    if (playing) { requestAnimationFrame(frame); }
  }
  function stop() { playing = false; playBtn.textContent = "Play"; }
  playBtn.addEventListener("click", () => {
    if (playing) { stop(); return; }
    if (index >= n - 1) { index = 0; }
    simT = t[index];
    playing = true; playBtn.textContent = "Pause"; last = performance.now();
    requestAnimationFrame(frame);
  });

  setIndex(0);
  live.dataset.ready = "true";
}

if (live) {
  if (!webglAvailable()) {
    document.getElementById("view3d-nowebgl").hidden = false;
    section.dataset.webgl = "false";
  } else {
    live.hidden = false;
    fetch(live.dataset.motionUrl, { headers: { Accept: "application/json" }, credentials: "same-origin" })
      .then((r) => { if (!r.ok) { throw new Error("HTTP " + r.status); } return r.json(); })
      .then(start)
      .catch((e) => {
        live.hidden = true;
        const p = document.getElementById("view3d-nowebgl");
        p.textContent = "The 3D view could not load its data (" + e.message + "): the plan and profile below show the geometry at the peak.";
        p.hidden = false;
        live.dataset.ready = "error";
      });
  }
}
