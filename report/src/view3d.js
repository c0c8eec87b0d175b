// The 3D view (three.js): the true stairs, the detected map polygons coloured by the tread they
// lie on, the eroded foothold regions, planned and executed foot rectangles, base and foot
// trajectories, and the robot's base and feet at the time of the slider. World z is up.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { indexAt } from './data.js';

const SIDE_COLOUR = { left: 0x1f77b4, right: 0xd62728 };

/** A colour per route position of a true surface (floor grey, treads around the hue circle). */
export function treadColour(routeIndex, count) {
  if (routeIndex <= 0) return new THREE.Color(0x9e9e9e);
  const c = new THREE.Color();
  c.setHSL(((routeIndex - 1) / Math.max(1, count - 1)) * 0.8, 0.75, 0.5);
  return c;
}

function pointInPolygon(poly, x, y) {
  let inside = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i], [xj, yj] = poly[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

/**
 * The true surface a map polygon lies on: the one whose outline contains the polygon's centroid
 * (xy) with the nearest height, within 6 cm; else the nearest in height within 3 cm; else null.
 */
export function matchSurface(surfaces, vertices) {
  if (!surfaces || !vertices.length) return null;
  const cx = vertices.reduce((s, v) => s + v[0], 0) / vertices.length;
  const cy = vertices.reduce((s, v) => s + v[1], 0) / vertices.length;
  const cz = vertices.reduce((s, v) => s + v[2], 0) / vertices.length;
  let best = null, bestDz = Infinity;
  for (const s of surfaces) {
    const dz = Math.abs(s.height - cz);
    if (dz < bestDz && dz < 0.06 && pointInPolygon(s.polygon, cx, cy)) { best = s; bestDz = dz; }
  }
  if (best) return best;
  for (const s of surfaces) {
    const dz = Math.abs(s.height - cz);
    if (dz < bestDz && dz < 0.03) { best = s; bestDz = dz; }
  }
  return best;
}

/** A filled polygon (xy outline) with z from zOf(x, y). */
function polygonMesh(xy, zOf, material) {
  const shape = new THREE.Shape(xy.map(([x, y]) => new THREE.Vector2(x, y)));
  const geom = new THREE.ShapeGeometry(shape);
  const pos = geom.attributes.position;
  for (let i = 0; i < pos.count; ++i) pos.setZ(i, zOf(pos.getX(i), pos.getY(i)));
  geom.computeVertexNormals();
  return new THREE.Mesh(geom, material);
}

function loop(points3, material) {
  const g = new THREE.BufferGeometry().setFromPoints(points3.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
  return new THREE.LineLoop(g, material);
}

/** Sole rectangle corners (world) for a sole origin (x, y, z) and yaw. */
function soleCorners(foot, x, y, z, yaw) {
  const toe = foot.ankle_to_toe, heel = foot.length - foot.ankle_to_toe, w = foot.width / 2;
  const c = Math.cos(yaw), s = Math.sin(yaw);
  return [[toe, w], [-heel, w], [-heel, -w], [toe, -w]].map(([u, v]) => [x + c * u - s * v, y + s * u + c * v, z]);
}

function trajectoryLine(traj, prefix, colour, dashed) {
  const xs = traj.num(prefix + '_x'), ys = traj.num(prefix + '_y'), zs = traj.num(prefix + '_z');
  const arr = new Float32Array(xs.length * 3);
  for (let i = 0; i < xs.length; ++i) { arr[3 * i] = xs[i]; arr[3 * i + 1] = ys[i]; arr[3 * i + 2] = zs[i]; }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(arr, 3));
  const m = dashed
    ? new THREE.LineDashedMaterial({ color: colour, dashSize: 0.02, gapSize: 0.015 })
    : new THREE.LineBasicMaterial({ color: colour });
  const line = new THREE.Line(g, m);
  if (dashed) line.computeLineDistances();
  return line;
}

/**
 * Builds the view in `canvasHost`; layer check boxes are added to `layersHost`.
 * Returns { setTime(t), layers, renderer, render }.
 */
export function createView(canvasHost, layersHost, model) {
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
  renderer.setClearColor(0xf4f6f8);
  canvasHost.appendChild(renderer.domElement);
  renderer.domElement.id = 'view3d-canvas';

  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(-2, -3, 5);
  scene.add(sun);

  const layers = {};
  const group = (name, label, visible = true) => {
    const g = new THREE.Group();
    g.name = name;
    g.visible = visible;
    scene.add(g);
    layers[name] = { group: g, label };
    return g;
  };

  const sc = model.scene;
  const surfaces = sc ? sc.surfaces : null;
  const route = sc ? sc.route : [];
  const routeIndex = (id) => Math.max(0, route.indexOf(id));
  const surfaceColour = (id) => treadColour(routeIndex(id), route.length);

  // --- true stairs -------------------------------------------------------------------------
  const stairs = group('stairs', 'true stairs');
  if (sc) {
    const solid = new THREE.MeshStandardMaterial({ color: 0xd8d2c4, roughness: 0.9, transparent: true, opacity: 0.85 });
    for (const b of sc.boxes) {
      const m = new THREE.Mesh(new THREE.BoxGeometry(2 * b.half[0], 2 * b.half[1], 2 * b.half[2]), solid);
      m.position.set(...b.center);
      m.quaternion.set(b.quat[1], b.quat[2], b.quat[3], b.quat[0]);
      stairs.add(m);
    }
    for (const p of sc.prisms) {
      const shape = new THREE.Shape(p.footprint.map(([x, y]) => new THREE.Vector2(x, y)));
      const g = new THREE.ExtrudeGeometry(shape, { depth: p.z_top - p.z_bottom, bevelEnabled: false });
      const m = new THREE.Mesh(g, solid);
      m.position.z = p.z_bottom;
      stairs.add(m);
    }
    for (const s of sc.surfaces) {
      const mat = new THREE.LineBasicMaterial({ color: surfaceColour(s.id).clone().multiplyScalar(0.6) });
      stairs.add(loop(s.polygon.map(([x, y]) => [x, y, s.height + 0.001]), mat));
    }
  }

  // --- detected map polygons, coloured by tread ------------------------------------------
  const mapGroup = group('map', 'map polygons');
  const mapPolys = (model.map && model.map.polygons) || [];
  for (const p of mapPolys) {
    const v = p.vertices;
    if (!v || v.length < 3) continue;
    const match = matchSurface(surfaces, v);
    const colour = match ? surfaceColour(match.id) : new THREE.Color(0x444444);
    const n = p.normal, d = p.offset;
    const zMean = v.reduce((s, q) => s + q[2], 0) / v.length;
    const zOf = n && Math.abs(n[2]) > 0.5 && typeof d === 'number'
      ? (x, y) => (d - n[0] * x - n[1] * y) / n[2] + 0.004 : () => zMean + 0.004;
    const mat = new THREE.MeshBasicMaterial({ color: colour, transparent: true, opacity: 0.55, side: THREE.DoubleSide, depthWrite: false });
    mapGroup.add(polygonMesh(v.map((q) => [q[0], q[1]]), zOf, mat));
    mapGroup.add(loop(v.map((q) => [q[0], q[1], zOf(q[0], q[1])]), new THREE.LineBasicMaterial({ color: colour.clone().multiplyScalar(0.5) })));
  }

  // --- eroded foothold regions (one set per step, shown for the step at the slider) ------
  const fhGroup = group('footholds', 'eroded foothold regions');
  const fhSets = [];
  const fh = model.footholds && model.footholds.steps ? model.footholds.steps : [];
  for (const s of fh) {
    const g = new THREE.Group();
    g.visible = false;
    const mat = new THREE.MeshBasicMaterial({ color: 0x2ca02c, transparent: true, opacity: 0.45, side: THREE.DoubleSide, depthWrite: false });
    for (const layer of s.layers || []) {
      for (const outline of layer.outlines || []) {
        if (outline.length < 3) continue;
        g.add(polygonMesh(outline, () => layer.z + 0.008, mat));
        g.add(loop(outline.map(([x, y]) => [x, y, layer.z + 0.008]), new THREE.LineBasicMaterial({ color: 0x1b6b1b })));
      }
    }
    for (const [key, colour] of [['primary', 0x006400], ['secondary', 0x8fbc8f]]) {
      if (!s[key]) continue;
      const m = new THREE.Mesh(new THREE.SphereGeometry(0.015, 12, 8), new THREE.MeshBasicMaterial({ color: colour }));
      m.position.set(...s[key]);
      g.add(m);
    }
    fhGroup.add(g);
    fhSets.push({ t: s.t, group: g });
  }

  // --- footsteps ---------------------------------------------------------------------------
  const plannedGroup = group('planned', 'planned footsteps');
  const executedGroup = group('executed', 'executed footsteps');
  const stepObjs = [];
  const st = model.steps;
  if (st) {
    const side = st.str('side'), tl = st.num('t_touchdown'), fail = st.str('failure');
    const P = ['planned_x', 'planned_y', 'planned_z', 'planned_yaw'].map((c) => st.num(c));
    const E = ['executed_x', 'executed_y', 'executed_z', 'executed_yaw'].map((c) => st.num(c));
    for (let i = 0; i < st.length; ++i) {
      const col = SIDE_COLOUR[side[i]] ?? 0x555555;
      const planned = loop(soleCorners(model.foot, P[0][i], P[1][i], P[2][i] + 0.006, P[3][i]),
        new THREE.LineBasicMaterial({ color: col }));
      plannedGroup.add(planned);
      const ec = soleCorners(model.foot, E[0][i], E[1][i], E[2][i] + 0.005, E[3][i]);
      const ex = polygonMesh(ec.map((q) => [q[0], q[1]]), () => E[2][i] + 0.005,
        new THREE.MeshBasicMaterial({ color: fail[i] ? 0xff00ff : col, transparent: true, opacity: 0.5, side: THREE.DoubleSide, depthWrite: false }));
      executedGroup.add(ex);
      stepObjs.push({ t: tl[i], executed: ex });
    }
  }
  // Contacts of the physical robot with a riser, a nosing or a side (the first of each step).
  const edgeGroup = group('edges', 'edge contacts');
  if (st && st.has('edge_x')) {
    const X = st.num('edge_x'), Y = st.num('edge_y'), Z = st.num('edge_z'), tl = st.num('t_touchdown');
    for (let i = 0; i < st.length; ++i) {
      if (!Number.isFinite(X[i])) continue;
      const m = new THREE.Mesh(new THREE.SphereGeometry(0.015, 12, 8), new THREE.MeshBasicMaterial({ color: 0xff0000 }));
      m.position.set(X[i], Y[i], Z[i]);
      edgeGroup.add(m);
      stepObjs.push({ t: tl[i], executed: m });
    }
  }

  // --- trajectories and the robot at time t -------------------------------------------------
  const trajGroup = group('trajectories', 'trajectories');
  const robot = group('robot', 'robot at t');
  const traj = model.traj;
  const lines = [];
  let ts = [];
  if (traj && traj.length) {
    ts = traj.num('t');
    for (const [prefix, colour, dashed] of [
      ['true_base', 0x222222, false], ['odom_fused', 0x9467bd, true],
      ['true_left', SIDE_COLOUR.left, false], ['true_right', SIDE_COLOUR.right, false],
      ['planned_left', 0x7fb2e5, true], ['planned_right', 0xeb9394, true]]) {
      if (!traj.has(prefix + '_x')) continue;
      const l = trajectoryLine(traj, prefix, colour, dashed);
      trajGroup.add(l);
      lines.push(l);
    }
  }
  const baseMarker = new THREE.Mesh(new THREE.SphereGeometry(0.04, 16, 12), new THREE.MeshStandardMaterial({ color: 0x333333 }));
  robot.add(baseMarker);
  const footMarkers = ['left', 'right'].map((s) => {
    const m = new THREE.Mesh(new THREE.BoxGeometry(model.foot.length, model.foot.width, 0.03),
      new THREE.MeshStandardMaterial({ color: SIDE_COLOUR[s] }));
    robot.add(m);
    return m;
  });
  const leg = ['left', 'right'].map(() => {
    const g = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]);
    const l = new THREE.Line(g, new THREE.LineBasicMaterial({ color: 0x333333 }));
    robot.add(l);
    return l;
  });

  // --- camera, controls ------------------------------------------------------------------------
  const box = new THREE.Box3();
  // Frame the paths and the surfaces above the floor (the floor box and the map's floor
  // polygon reach far to the sides).
  box.expandByObject(trajGroup);
  if (sc) {
    for (const s of sc.surfaces) {
      if (s.id === route[0]) continue;
      for (const [x, y] of s.polygon) box.expandByPoint(new THREE.Vector3(x, y, s.height));
    }
  }
  if (box.isEmpty()) box.expandByObject(mapGroup);
  box.expandByScalar(0.15);
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
  const centre = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3()).length();
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100 * size);
  camera.up.set(0, 0, 1);
  camera.position.copy(centre).add(new THREE.Vector3(-0.3, -0.5, 0.38).multiplyScalar(size * 0.75));
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();

  const render = () => renderer.render(scene, camera);
  const resize = () => {
    const w = canvasHost.clientWidth || 800, h = canvasHost.clientHeight || 500;
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  };
  controls.addEventListener('change', render);
  window.addEventListener('resize', resize);

  function setTime(t) {
    if (ts.length) {
      const i = indexAt(ts, t);
      for (const l of lines) l.geometry.setDrawRange(0, i + 1);
      const at = (p) => [traj.num(p + '_x')[i], traj.num(p + '_y')[i], traj.num(p + '_z')[i], traj.num(p + '_yaw')[i]];
      const b = at('true_base');
      baseMarker.position.set(b[0], b[1], b[2]);
      ['true_left', 'true_right'].forEach((p, k) => {
        const f = at(p);
        const off = (model.foot.ankle_to_toe - (model.foot.length - model.foot.ankle_to_toe)) / 2;
        footMarkers[k].position.set(f[0] + Math.cos(f[3]) * off, f[1] + Math.sin(f[3]) * off, f[2] + 0.015);
        footMarkers[k].rotation.set(0, 0, f[3]);
        const pos = leg[k].geometry.attributes.position;
        pos.setXYZ(0, b[0], b[1], b[2]);
        pos.setXYZ(1, f[0], f[1], f[2] + 0.06);
        pos.needsUpdate = true;
      });
    }
    for (const s of stepObjs) s.executed.visible = !(s.t > t);
    let current = -1;
    for (let k = 0; k < fhSets.length; ++k) if (fhSets[k].t <= t) current = k;
    if (current < 0 && fhSets.length) current = 0;
    fhSets.forEach((s, k) => { s.group.visible = k === current; });
    render();
  }

  for (const [name, l] of Object.entries(layers)) {
    const label = document.createElement('label');
    const cb = document.createElement('input');
    cb.type = 'checkbox';
    cb.checked = l.group.visible;
    cb.dataset.layer = name;
    cb.addEventListener('change', () => { l.group.visible = cb.checked; render(); });
    label.append(cb, ' ' + l.label);
    layersHost.appendChild(label);
  }
  const legend = [
    { colour: '#1f77b4', label: 'left foot' }, { colour: '#d62728', label: 'right foot' },
    { colour: '#ff00ff', label: 'failed step' }, { colour: '#2ca02c', label: 'eroded foothold region (step at t)' },
    { colour: '#222222', label: 'true base path' }, { colour: '#9467bd', label: 'odom_fused base path (dashed)' },
  ];
  if (edgeGroup.children.length) legend.push({ colour: '#ff0000', label: 'edge contact (physical robot)' });
  for (const id of new Set(route)) {
    const s = surfaces.find((q) => q.id === id);
    if (s) legend.push({ colour: '#' + surfaceColour(id).getHexString(), label: s.name });
  }
  resize();
  return { setTime, legend, layers, renderer, render, resize, tRange: ts.length ? [ts[0], ts[ts.length - 1]] : [0, 0] };
}
