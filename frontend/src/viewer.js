/**
 * The 3-D player (three.js): bones as solid limbs (one instanced cylinder per bone, a
 * sphere per joint) coloured by Buyo-fu part, the lanes' label colours; the selected
 * part highlighted (the others paler); a ground shadow (the figure flattened onto the
 * floor); an optional trail of the selected part's end point over its current
 * primitive. The camera frames the performer on load and on each preset, and can follow
 * them. It draws the hub's `frame` and renders on demand (after a frame change, a resize
 * or a camera move), not in a loop.
 */

import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { bonePairs, bounds } from "./model/motion.js";
import { NO_PART_COLOR, PART_COLORS, endPointIndex, pointParts, rootIndex, shownBoundaries } from "./model/parts.js";
import { primitiveAt } from "./model/timeaxis.js";

export const CAMERA_PRESETS = ["front", "side", "back", "top"];

const TRAIL_MAX = 4000; // samples of the trail (a longer primitive is drawn decimated)

/** True when WebGL runs on a software rasteriser (the renderer's unmasked name). */
function softwareRenderer(renderer) {
  try {
    const gl = renderer.getContext();
    const info = gl.getExtension("WEBGL_debug_renderer_info");
    const name = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    return /swiftshader|llvmpipe|softpipe|software/i.test(String(name));
  } catch {
    return false;
  }
}

export function createViewer(container, hub) {
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    // Without a GPU (a software rasteriser: SwiftShader, llvmpipe) multisampling costs
    // more than the whole figure: the limbs are drawn without it there.
    if (softwareRenderer(renderer)) {
      renderer.forceContextLoss(); // free the first context now, not at collection
      renderer.dispose();
      renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
    }
  } catch (err) {
    return { ok: false, error: err };
  }
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setClearColor(0xf7f5f0);
  container.appendChild(renderer.domElement);
  renderer.domElement.setAttribute("aria-hidden", "true");

  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 500);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.addEventListener("change", render);

  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8578, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.4);
  sun.position.set(2, 5, 3);
  scene.add(sun);

  const grid = new THREE.GridHelper(10, 20, 0x999999, 0xd4d0c8);
  scene.add(grid);

  const limbGeom = new THREE.CylinderGeometry(1, 1, 1, 8, 1, false);
  limbGeom.translate(0, 0.5, 0); // from the parent (y = 0) to the child (y = 1)
  const jointGeom = new THREE.SphereGeometry(1, 10, 6);
  const solid = new THREE.MeshLambertMaterial({ color: 0xffffff });
  const shadowMat = new THREE.MeshBasicMaterial({ color: 0x2b2924, transparent: true, opacity: 0.16, depthWrite: false });

  const root = new THREE.Group(); // mirrored as a whole for the mirror view
  scene.add(root);
  let limbs = null;
  let balls = null;
  let limbShadow = null;
  let ballShadow = null;
  const trailGeom = new THREE.BufferGeometry();
  const trailBuf = new Float32Array(TRAIL_MAX * 3);
  trailGeom.setAttribute("position", new THREE.BufferAttribute(trailBuf, 3));
  trailGeom.setDrawRange(0, 0);
  const trailMat = new THREE.LineBasicMaterial({ color: 0x000000 });
  const trail = new THREE.Line(trailGeom, trailMat);
  trail.frustumCulled = false;
  root.add(trail);

  let motion = null;
  let pairs = [];
  let parts = []; // part of each point (or null)
  let box = null;
  let radius = 0.025;
  let floorY = 0;
  let mirrored = false;
  let following = false;
  let trailOn = false;
  let lastCentre = null;
  let lastPreset = "front";

  const m4 = new THREE.Matrix4();
  const flat = new THREE.Matrix4();
  const q = new THREE.Quaternion();
  const up = new THREE.Vector3(0, 1, 0);
  const a = new THREE.Vector3();
  const b = new THREE.Vector3();
  const dir = new THREE.Vector3();
  const s3 = new THREE.Vector3();
  const hidden = new THREE.Matrix4().makeScale(0, 0, 0);

  function render() {
    // synchronous: one render per cursor move or camera change is cheap for a skeleton
    renderer.render(scene, camera);
  }

  function resize() {
    const w = container.clientWidth || 640;
    const h = container.clientHeight || 400;
    renderer.setSize(w, h, false);
    renderer.domElement.style.width = "100%";
    renderer.domElement.style.height = "100%";
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  }

  const P = (f, i, out) => {
    const k = (f * motion.nPoints + i) * 3;
    const p = motion.positions;
    return out.set(p[k], p[k + 1], p[k + 2]);
  };
  const finite = (v) => Number.isFinite(v.x) && Number.isFinite(v.y) && Number.isFinite(v.z);

  function colours() {
    if (!limbs) return;
    const sel = hub.state.part;
    const c = new THREE.Color();
    const grey = new THREE.Color(0xd8d4cc);
    const tint = (part) => {
      c.set(part ? PART_COLORS[part] : NO_PART_COLOR);
      if (sel && part !== sel) c.lerp(grey, 0.6); // the selected part stands out
      return c;
    };
    pairs.forEach(([child], i) => limbs.setColorAt(i, tint(parts[child])));
    for (let i = 0; i < motion.nPoints; i += 1) balls.setColorAt(i, tint(parts[i]));
    for (const mesh of [limbs, balls]) if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
    trailMat.color.set(sel ? PART_COLORS[sel] : "#000000");
  }

  function draw(frame) {
    if (!motion) return;
    const sel = hub.state.part;
    flat.makeScale(1, 0.001, 1).setPosition(0, floorY + 0.002, 0);
    pairs.forEach(([c, p], i) => {
      P(frame, p, a);
      P(frame, c, b);
      if (!finite(a) || !finite(b)) {
        limbs.setMatrixAt(i, hidden); // a bone with a missing end is not drawn
        limbShadow.setMatrixAt(i, hidden);
        return;
      }
      dir.subVectors(b, a);
      const len = dir.length();
      if (len < 1e-6) {
        limbs.setMatrixAt(i, hidden);
        limbShadow.setMatrixAt(i, hidden);
        return;
      }
      q.setFromUnitVectors(up, dir.divideScalar(len));
      const r = radius * (sel && parts[c] === sel ? 1.35 : 1);
      m4.compose(a, q, s3.set(r, len, r));
      limbs.setMatrixAt(i, m4);
      limbShadow.setMatrixAt(i, m4.premultiply(flat));
    });
    for (let i = 0; i < motion.nPoints; i += 1) {
      P(frame, i, a);
      if (!finite(a)) {
        balls.setMatrixAt(i, hidden);
        ballShadow.setMatrixAt(i, hidden);
        continue;
      }
      const r = radius * (sel && parts[i] === sel ? 1.7 : 1.35);
      m4.makeScale(r, r, r).setPosition(a);
      balls.setMatrixAt(i, m4);
      ballShadow.setMatrixAt(i, m4.premultiply(flat));
    }
    for (const mesh of [limbs, balls, limbShadow, ballShadow]) mesh.instanceMatrix.needsUpdate = true;
    if (following) followTo(frame);
    drawTrail(frame);
    render();
  }

  /** The trail: the selected part's end point from its primitive's start to this frame. */
  function drawTrail(frame) {
    const cap = hub.state.capture;
    const part = hub.state.part;
    const idx = trailOn && part && cap ? endPointIndex(cap, part) : -1;
    if (idx < 0) {
      trailGeom.setDrawRange(0, 0);
      return;
    }
    const { start } = primitiveAt(shownBoundaries(hub.state.run, hub.state.edit, part), frame, motion.nFrames);
    const stride = Math.max(1, Math.ceil((frame - start + 1) / TRAIL_MAX));
    let n = 0;
    for (let f = start; f <= frame && n < TRAIL_MAX; f += stride) {
      P(f, idx, a);
      if (!finite(a)) continue;
      trailBuf[n * 3] = a.x;
      trailBuf[n * 3 + 1] = a.y;
      trailBuf[n * 3 + 2] = a.z;
      n += 1;
    }
    trailGeom.attributes.position.needsUpdate = true;
    trailGeom.setDrawRange(0, n);
  }

  /** The pose's box at a frame (finite points only), or null. */
  function poseBox(frame) {
    const min = [Infinity, Infinity, Infinity];
    const max = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < motion.nPoints; i += 1) {
      P(frame, i, a);
      if (!finite(a)) continue;
      const v = [a.x, a.y, a.z];
      for (let k = 0; k < 3; k += 1) {
        if (v[k] < min[k]) min[k] = v[k];
        if (v[k] > max[k]) max[k] = v[k];
      }
    }
    return Number.isFinite(min[0]) ? { min, max } : null;
  }

  function centreOf(frame) {
    const cap = hub.state.capture;
    const r = cap ? rootIndex(cap) : -1;
    if (r >= 0) {
      P(frame, r, b);
      if (finite(b)) return b.clone();
    }
    const pb = poseBox(frame);
    return pb ? new THREE.Vector3((pb.min[0] + pb.max[0]) / 2, 0, (pb.min[2] + pb.max[2]) / 2) : null;
  }

  /** Follow: move the camera and its target by the performer's horizontal travel. */
  function followTo(frame) {
    const c = centreOf(frame);
    if (!c) return;
    if (lastCentre) {
      const dx = (c.x - lastCentre.x) * (mirrored ? -1 : 1);
      const dz = c.z - lastCentre.z;
      camera.position.x += dx;
      camera.position.z += dz;
      controls.target.x += dx;
      controls.target.z += dz;
      controls.update();
    }
    lastCentre = c;
  }

  /** Frame the performer as they stand at the cursor, seen from `name`. */
  function preset(name) {
    if (!motion) return;
    lastPreset = name;
    const pb = poseBox(hub.state.frame) || box;
    const min = pb.min;
    const max = pb.max;
    const cx = ((min[0] + max[0]) / 2) * (mirrored ? -1 : 1);
    const cy = (min[1] + max[1]) / 2;
    const cz = (min[2] + max[2]) / 2;
    const height = Math.max(max[1] - min[1], 0.5);
    const wide = Math.max(max[0] - min[0], max[2] - min[2], 0.3);
    const tan = Math.tan(THREE.MathUtils.degToRad(camera.fov / 2));
    const aspect = camera.aspect || 1;
    // the pose's height (or, from the top, its width) fills about 80 % of the view
    const fitH = name === "top" ? wide : height;
    const d = Math.max(fitH / 2 / tan, wide / 2 / (tan * aspect)) / 0.8 + wide / 2;
    const offsets = {
      front: [0, 0.12, 1],
      side: [1, 0.12, 0],
      back: [0, 0.12, -1],
      top: [0, 1, 0.001],
    };
    const o = new THREE.Vector3(...(offsets[name] || offsets.front)).normalize();
    camera.position.set(cx + o.x * d, cy + o.y * d, cz + o.z * d);
    controls.target.set(cx, cy, cz);
    controls.update();
    lastCentre = centreOf(hub.state.frame);
    render();
  }

  function setMirror(on) {
    mirrored = on;
    root.scale.x = on ? -1 : 1;
    preset(lastPreset);
    return mirrored;
  }

  function setFollow(on) {
    following = on;
    lastCentre = motion ? centreOf(hub.state.frame) : null;
    if (on) preset(lastPreset);
    return following;
  }

  function setTrail(on) {
    trailOn = on;
    if (motion) draw(hub.state.frame);
    return trailOn;
  }

  function makeMeshes(nBones, nPoints) {
    for (const mesh of [limbs, balls, limbShadow, ballShadow]) {
      if (mesh) {
        root.remove(mesh);
        mesh.dispose();
      }
    }
    limbs = new THREE.InstancedMesh(limbGeom, solid, Math.max(1, nBones));
    balls = new THREE.InstancedMesh(jointGeom, solid, Math.max(1, nPoints));
    limbShadow = new THREE.InstancedMesh(limbGeom, shadowMat, Math.max(1, nBones));
    ballShadow = new THREE.InstancedMesh(jointGeom, shadowMat, Math.max(1, nPoints));
    limbs.count = nBones;
    limbShadow.count = nBones;
    balls.count = nPoints;
    ballShadow.count = nPoints;
    for (const mesh of [limbs, balls, limbShadow, ballShadow]) {
      mesh.frustumCulled = false; // the instances move: no bounding sphere to keep
      mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
    }
    limbShadow.renderOrder = -1;
    ballShadow.renderOrder = -1;
    root.add(limbShadow, ballShadow, limbs, balls);
  }

  hub.on("motion", (m) => {
    motion = m;
    const cap = hub.state.capture;
    const parents = cap.skeleton.parents;
    pairs = bonePairs(parents).filter(([c, p]) => c < m.nPoints && p < m.nPoints);
    parts = pointParts(cap);
    box = bounds(m);
    floorY = box.min[1];
    const pb = poseBox(hub.state.frame) || box;
    radius = Math.min(Math.max((pb.max[1] - pb.min[1]) * 0.014, 0.008), 0.05);
    makeMeshes(pairs.length, m.nPoints);
    colours();
    grid.position.set(box.center[0], floorY, box.center[2]);
    draw(hub.state.frame);
    preset("front");
  });
  hub.on("frame", (f) => draw(f));
  hub.on("part", () => {
    colours();
    if (motion) draw(hub.state.frame);
  });
  const redrawTrail = () => {
    if (motion && trailOn) draw(hub.state.frame);
  };
  hub.on("run", redrawTrail);
  hub.on("edit", redrawTrail);

  new ResizeObserver(resize).observe(container);
  resize();
  return {
    ok: true,
    preset,
    setMirror,
    setFollow,
    setTrail,
    isMirrored: () => mirrored,
    isFollowing: () => following,
    hasTrail: () => trailOn,
    canvas: renderer.domElement,
    /** The pose's screen box in CSS pixels of the canvas (tests: the figure is framed). */
    screenBox() {
      if (!motion) return null;
      const pb = poseBox(hub.state.frame);
      if (!pb) return null;
      const w = container.clientWidth;
      const h = container.clientHeight;
      let x0 = Infinity;
      let y0 = Infinity;
      let x1 = -Infinity;
      let y1 = -Infinity;
      for (let i = 0; i < motion.nPoints; i += 1) {
        P(hub.state.frame, i, a);
        if (!finite(a)) continue;
        a.x *= mirrored ? -1 : 1;
        a.project(camera);
        const x = ((a.x + 1) / 2) * w;
        const y = ((1 - a.y) / 2) * h;
        x0 = Math.min(x0, x);
        x1 = Math.max(x1, x);
        y0 = Math.min(y0, y);
        y1 = Math.max(y1, y);
      }
      return { x0, y0, x1, y1, width: w, height: h };
    },
  };
}
