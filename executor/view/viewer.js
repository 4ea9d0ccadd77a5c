// The 3-D view of bimanual's pages (the replay page and the server's command page).
// BimanualViewer(container, robot, scene): the robot drawn from its collision primitives
// and moved by forward kinematics, the scene's obstacles, slots and objects, the virtual
// wall and the threshold bands; z up, metres, the robot's base frame = world.
"use strict";

// Every uncaught error of the page is kept (tests read window.__errors) and shown in the
// page's #errors box: a page that fails says so instead of showing nothing.
window.__errors = [];
window.__fail = function (msg) {
  window.__errors.push(String(msg));
  const box = document.getElementById("errors");
  if (box) {
    box.style.display = "block";
    box.textContent = "The page hit an error: " + window.__errors.join("\n");
  }
};
window.addEventListener("error", (e) => window.__fail(e.message + (e.filename ? " (" + e.filename + ":" + e.lineno + ")" : "")));
window.addEventListener("unhandledrejection", (e) => window.__fail(e.reason));

// It is inlined before three.js: THREE is needed only when a view is made.
window.BimanualViewer = function (container, R, S) {
  // no MSAA and at most 1.5 device pixels per CSS pixel: the page must play smoothly on a
  // software renderer too (headless Chromium, virtual machines)
  const renderer = new THREE.WebGLRenderer({ antialias: false, powerPreference: "high-performance" });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 1.5));
  container.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color("#e9edf2");
  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 50);
  camera.up.set(0, 0, 1);
  const HOME = { eye: new THREE.Vector3(2.75, -1.75, 2.35), at: new THREE.Vector3(0.45, 0, 0.95) };
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  function resetCamera() { camera.position.copy(HOME.eye); controls.target.copy(HOME.at); controls.update(); }
  resetCamera();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x9aa3ad, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(2, -1.5, 4);
  scene.add(sun);
  const grid = new THREE.GridHelper(4, 20, 0xb8c0ca, 0xd3d8de);
  grid.rotation.x = Math.PI / 2;
  scene.add(grid);

  const ALIGN = new THREE.Matrix4().makeRotationX(Math.PI / 2);  // three's cylinders run along y, ours along z
  function geometryOf(shape, size) {
    if (shape === "box") return [new THREE.BoxGeometry(size[0], size[1], size[2]), false];
    if (shape === "sphere") return [new THREE.SphereGeometry(size[0], 20, 14), false];
    if (shape === "capsule") return [new THREE.CapsuleGeometry(size[0], size[1], 6, 16), true];
    return [new THREE.CylinderGeometry(size[0], size[0], size[1], 28), true];
  }
  function mesh(shape, size, color, opts) {
    const [geo, aligned] = geometryOf(shape, size);
    const mat = new THREE.MeshLambertMaterial(Object.assign({ color }, opts || {}));  // cheaper per pixel than PBR
    const m = new THREE.Mesh(geo, mat);
    m.matrixAutoUpdate = false;
    m.userData.align = aligned;
    scene.add(m);
    return m;
  }
  function place(m, M) {
    m.matrix.copy(M);
    if (m.userData.align) m.matrix.multiply(ALIGN);
    m.matrixWorldNeedsUpdate = true;
  }
  const fromArray = (a) => new THREE.Matrix4().fromArray(a);

  // robot
  const jointPlacement = R.joints.map((j) => fromArray(j.placement));
  const jointAxis = R.joints.map((j) => new THREE.Vector3().fromArray(j.axis).normalize());
  const PART = { arm: "#7d8fa8", hand: "#465a78", body: "#b0b8c4" };
  const robotMeshes = R.geoms.map((g) => ({ g, m: mesh(g.shape, g.size, PART[g.part] || PART.body), P: fromArray(g.placement) }));
  const jointWorld = R.joints.map(() => new THREE.Matrix4());
  const tmp = new THREE.Matrix4();
  function poseRobot(q) {
    R.joints.forEach((j, i) => {
      const M = jointWorld[i];
      if (j.parent >= 0) M.copy(jointWorld[j.parent]); else M.identity();
      M.multiply(jointPlacement[i]);
      if (j.type === "R") tmp.makeRotationAxis(jointAxis[i], q[j.q]);
      else tmp.makeTranslation(jointAxis[i].x * q[j.q], jointAxis[i].y * q[j.q], jointAxis[i].z * q[j.q]);
      M.multiply(tmp);
    });
    for (const r of robotMeshes) {
      if (r.g.joint >= 0) tmp.multiplyMatrices(jointWorld[r.g.joint], r.P); else tmp.copy(r.P);
      place(r.m, tmp);
    }
  }

  // scene: obstacles, slots, objects, wall, bands
  for (const o of S.obstacles) place(mesh(o.shape, o.size, o.support ? "#c9a97a" : "#a7adb5"), fromArray(o.matrix));
  const slotMat = new THREE.LineBasicMaterial({ color: 0x3b4a5e });
  for (const s of S.slots) {
    const line = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.PlaneGeometry(0.06, 0.06)), slotMat);
    line.position.set(s.pose[0], s.pose[1], s.pose[2] + 0.0015);
    line.rotation.z = s.pose[3];
    scene.add(line);
  }
  const OBJ_COLOR = { cube: "#d64541", carafe: "#4aa3c8", glass: "#9fd3e6", teabox: "#7a9a3a" };
  const objects = {};
  for (const [name, o] of Object.entries(S.objects)) objects[name] = { m: mesh(o.shape, o.size, OBJ_COLOR[o.type] || "#d64541"), offset: fromArray(o.offset) };
  const q0 = new THREE.Quaternion(), p0 = new THREE.Vector3(), one = new THREE.Vector3(1, 1, 1);
  function poseObject(name, p) {  // p: [x, y, z, qx, qy, qz, qw], the object's bottom centre
    const ob = objects[name];
    if (!ob) return;
    tmp.compose(p0.set(p[0], p[1], p[2]), q0.set(p[3], p[4], p[5], p[6]), one);
    place(ob.m, tmp.multiply(ob.offset));
  }
  const wall = mesh("box", S.wall.size, "#5c6bc0", { transparent: true, opacity: 0.35, depthWrite: false });
  place(wall, fromArray(S.wall.matrix));
  const B = S.bands;
  function band(y0, y1, color) {
    const m = mesh("box", [B.x[1] - B.x[0], Math.abs(y1 - y0), B.z[1] - B.z[0]], color, { transparent: true, opacity: 0.16, depthWrite: false, side: THREE.DoubleSide });
    place(m, new THREE.Matrix4().makeTranslation((B.x[0] + B.x[1]) / 2, (y0 + y1) / 2, (B.z[0] + B.z[1]) / 2));
    return m;
  }
  const bands = [band(B.wall_y, B.th_left, "#43a047"), band(B.th_right, B.wall_y, "#fb8c00")];
  wall.visible = !!S.wall.enabled;
  bands.forEach((b) => { b.visible = false; });

  function ghost(points, color) {  // a planned path, drawn faint (a physics run: where the plan had the TCP)
    const v = points.map((p) => new THREE.Vector3(p[0], p[1], p[2]));
    const pairs = v.slice(1).flatMap((p, i) => [v[i], p]);  // the bundle has line segments, not polylines
    const line = new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(pairs), new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.7 }));
    scene.add(line);
    return line;
  }

  const MARK_COLOR = { drop: 0xc62828, slip: 0xf9a825, push: 0x8e24aa, contact: 0xd81b60 };
  function marker(at, kind) {  // a physics run: where something went wrong (a ring-less sphere, drawn over everything)
    const m = new THREE.Mesh(new THREE.SphereGeometry(0.018, 16, 10),
      new THREE.MeshBasicMaterial({ color: MARK_COLOR[kind] || 0x333333, transparent: true, opacity: 0.85, depthTest: false }));
    m.position.set(at[0], at[1], at[2]);
    m.renderOrder = 10;
    scene.add(m);
    return m;
  }

  const view = {
    renders: 0,
    poseRobot,
    poseObject,
    ghost,
    marker,
    show(what, on) { if (what === "wall") wall.visible = on; else bands.forEach((b) => { b.visible = on; }); view.render(); },
    render() { renderer.render(scene, camera); view.renders++; },
    resize() {
      const w = container.clientWidth, h = container.clientHeight;
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
    },
    resetCamera() { resetCamera(); view.render(); },
    project(p) {  // world point [x, y, z] -> CSS pixels
      const v = new THREE.Vector3(p[0], p[1], p[2]).project(camera);
      const r = renderer.domElement.getBoundingClientRect();
      return [r.left + ((v.x + 1) / 2) * r.width, r.top + ((1 - v.y) / 2) * r.height];
    },
  };
  controls.addEventListener("change", () => view.render());
  return view;
};
