/**
 * The clip player: a primitive (a frame range of a capture) played looped in a small
 * three.js view, or several primitives played one after another (the whole looped).
 *
 * Many clips play side by side in a gallery, more than a browser gives WebGL contexts,
 * so every clip of a page shares one off-screen WebGLRenderer (a "stage"): each clip is
 * a 2-D canvas, and a tick renders the clips whose frame changed into the shared
 * renderer and copies the picture to their canvas. Only clips on screen are drawn
 * (IntersectionObserver). The motion comes through api.js exactly as on the capture
 * page (`GET /api/captures/{id}/` for the skeleton, `.../motion/` for the positions),
 * fetched once per capture and shared by every clip of it.
 *
 *   import { playPrimitive, playSequence } from "./clip.js";
 *   const clip = playPrimitive(container, primitive);          // looped
 *   const seq = playSequence(container, members, { onItem });  // one after another
 *   clip.pause(); clip.play(); clip.destroy();
 *
 * The container gets `data-frame` (the frame shown) and, for a sequence, `data-index`
 * (the member shown), for tests and for captions.
 */

import * as THREE from "three";
import * as api from "./api.js";
import { bonePairs, decodeMotion, fillFrame } from "./model/motion.js";
import { clipCamera, clipRange, loopFrame, partPoints, rangeBounds, sequenceAt } from "./model/clip.js";
import { t } from "./i18n.js";

const BACKGROUND = 0xf7f5f0;
const BONE = 0x7d8b99; // the rest of the body
const PART_BONE = 0xb3261e; // the primitive's part
const JOINT = 0x1b3a5c;

const MIN_PAINT_MS = 30;
const takes = new Map(); // capture id → Promise<{capture, motion}>

/** The capture record and its decoded motion, fetched once per capture per page. */
export function loadTake(captureId) {
  if (!takes.has(captureId)) {
    const p = Promise.all([api.getCapture(captureId), api.getMotion(captureId)]).then(([capture, m]) => ({
      capture,
      motion: decodeMotion(m.buffer, m.nFrames, m.nPoints, m.fps),
    }));
    p.catch(() => takes.delete(captureId)); // a failed fetch may be tried again
    takes.set(captureId, p);
  }
  return takes.get(captureId);
}

/** One primitive's drawing: its own scene and camera over a take, drawn at a frame. */
function makeView(take, primitive) {
  const { capture, motion } = take;
  const { start, end } = clipRange(primitive, motion.nFrames);
  const own = new Set(partPoints(capture.skeleton, capture.part_map, primitive.part));
  const pairs = bonePairs(capture.skeleton.parents).filter(([c, p]) => c < motion.nPoints && p < motion.nPoints);
  const partPairs = pairs.filter(([c, p]) => own.has(c) && own.has(p));
  const restPairs = pairs.filter(([c, p]) => !(own.has(c) && own.has(p)));
  const scene = new THREE.Scene();
  const restBuf = new Float32Array(Math.max(1, restPairs.length) * 6);
  const partBuf = new Float32Array(Math.max(1, partPairs.length) * 6);
  const pointBuf = new Float32Array(motion.nPoints * 3);
  const scratch = new Float32Array(motion.nPoints * 3);
  const restGeom = new THREE.BufferGeometry();
  restGeom.setAttribute("position", new THREE.BufferAttribute(restBuf, 3));
  const partGeom = new THREE.BufferGeometry();
  partGeom.setAttribute("position", new THREE.BufferAttribute(partBuf, 3));
  const jointGeom = new THREE.BufferGeometry();
  jointGeom.setAttribute("position", new THREE.BufferAttribute(pointBuf, 3));
  scene.add(new THREE.LineSegments(restGeom, new THREE.LineBasicMaterial({ color: BONE })));
  scene.add(new THREE.LineSegments(partGeom, new THREE.LineBasicMaterial({ color: PART_BONE })));
  scene.add(new THREE.Points(jointGeom, new THREE.PointsMaterial({ color: JOINT, size: 3, sizeAttenuation: false })));

  // frame the whole range (a dancer travels); a take of one arm's markers is small
  const box = rangeBounds(motion, start, end);
  const grid = new THREE.GridHelper(4, 8, 0xb0b0b0, 0xdedede);
  grid.position.set(box.center[0], box.min[1], box.center[2]);
  scene.add(grid);
  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 200);
  const view = clipCamera(box);
  camera.position.set(...view.position);
  camera.lookAt(...view.target);

  function setFrame(frame) {
    const f = Math.max(start, Math.min(end - 1, frame));
    const shown = fillFrame(motion, f, restPairs, restBuf, pointBuf);
    const own2 = fillFrame(motion, f, partPairs, partBuf, scratch);
    restGeom.setDrawRange(0, shown.bones * 2);
    partGeom.setDrawRange(0, own2.bones * 2);
    jointGeom.setDrawRange(0, shown.points);
    for (const g of [restGeom, partGeom, jointGeom]) g.attributes.position.needsUpdate = true;
    return f;
  }

  function dispose() {
    scene.traverse((o) => {
      if (o.geometry) o.geometry.dispose();
      if (o.material) o.material.dispose();
    });
  }

  return { scene, camera, start, end, fps: motion.fps, setFrame, dispose };
}

/**
 * A stage: the shared renderer and the one animation loop of a page's clips.
 * @returns {{ok: boolean, add: Function, clips: Set}}
 */
export function createClipStage() {
  let renderer = null;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(1); // sizes below are device pixels
    renderer.setClearColor(BACKGROUND);
  } catch {
    renderer = null;
  }
  const clips = new Set();
  let raf = 0;
  let bufW = 0;
  let bufH = 0;

  const observer =
    typeof IntersectionObserver !== "undefined"
      ? new IntersectionObserver((entries) => {
          for (const e of entries) {
            const c = e.target.__clip;
            if (c) c.visible = e.isIntersecting;
          }
          wake();
        })
      : null;

  function paint(clip, view) {
    const w = clip.canvas.width;
    const h = clip.canvas.height;
    if (!w || !h) return;
    if (w > bufW || h > bufH) {
      bufW = Math.max(bufW, w);
      bufH = Math.max(bufH, h);
      renderer.setSize(bufW, bufH, false);
    }
    view.camera.aspect = w / h;
    view.camera.updateProjectionMatrix();
    renderer.setViewport(0, 0, w, h);
    renderer.render(view.scene, view.camera);
    // the viewport is the buffer's lower-left corner; canvas rows count from the top
    clip.ctx.drawImage(renderer.domElement, 0, bufH - h, w, h, 0, 0, w, h);
  }

  function tick(now) {
    raf = 0;
    let again = false;
    for (const clip of clips) {
      if (!clip.ready) continue;
      const due = clip.dirty || (clip.playing && clip.visible);
      if (!due) continue;
      if (clip.playing && clip.visible) again = true;
      // at most ~30 pictures a second per clip: a gallery of dozens stays light
      if (!clip.dirty && now - clip.paintedAt < MIN_PAINT_MS) continue;
      const pos = clip.position(now);
      if (pos && (clip.dirty || pos.key !== clip.shownKey)) {
        const view = clip.views[pos.index];
        view.setFrame(pos.frame);
        paint(clip, view);
        clip.paintedAt = now;
        clip.shownKey = pos.key;
        clip.report(pos);
      }
      clip.dirty = false;
    }
    if (again) raf = requestAnimationFrame(tick);
  }

  function wake() {
    if (!raf) raf = requestAnimationFrame(tick);
  }

  /**
   * A clip in `container` playing `items` (primitives: {capture, part, start_frame,
   * end_frame}). One item loops; several play one after another.
   * @param {object} opts  speed (1), autoplay (true), onItem(index, primitive), onError(err)
   */
  function add(container, items, opts = {}) {
    const { speed = 1, autoplay = true, onItem = null, onError = null } = opts;
    if (container.__clip && container.__clip.api) container.__clip.api.destroy();
    const canvas = document.createElement("canvas");
    canvas.className = "clip-canvas";
    canvas.setAttribute("role", "img");
    container.classList.add("clip");
    container.replaceChildren(canvas);
    const clip = {
      canvas,
      ctx: canvas.getContext("2d"),
      items,
      views: [],
      ready: false,
      playing: autoplay,
      visible: !observer,
      dirty: true,
      offset: 0, // seconds played before the last (re)start
      startedAt: performance.now(),
      shownKey: null,
      paintedAt: -Infinity,
      lastIndex: -1,
    };
    container.__clip = clip;
    if (observer) observer.observe(container);
    const ro = new ResizeObserver(() => {
      const dpr = Math.min(window.devicePixelRatio || 1, 2);
      canvas.width = Math.max(1, Math.round(container.clientWidth * dpr));
      canvas.height = Math.max(1, Math.round(container.clientHeight * dpr));
      clip.dirty = true;
      wake();
    });
    ro.observe(container);

    clip.elapsed = (now) => clip.offset + (clip.playing ? (now - clip.startedAt) / 1000 : 0);
    clip.position = (now) => {
      const e = clip.elapsed(now);
      if (clip.views.length === 1) {
        const v = clip.views[0];
        const frame = loopFrame(e, v.fps, v.start, v.end, speed);
        return { index: 0, frame, key: `0:${frame}` };
      }
      const at = sequenceAt(e, clip.views, speed);
      return at && { index: at.index, frame: at.frame, key: `${at.index}:${at.frame}` };
    };
    clip.report = (pos) => {
      container.dataset.frame = String(pos.frame);
      container.dataset.index = String(pos.index);
      if (pos.index !== clip.lastIndex) {
        clip.lastIndex = pos.index;
        if (onItem) onItem(pos.index, items[pos.index]);
      }
    };

    const api_ = {
      container,
      /** Resolves once every item's motion is loaded (rejects with the first error). */
      ready: null,
      play() {
        if (clip.playing) return;
        clip.startedAt = performance.now();
        clip.playing = true;
        container.dataset.playing = "true";
        wake();
      },
      pause() {
        if (!clip.playing) return;
        clip.offset = clip.elapsed(performance.now());
        clip.playing = false;
        container.dataset.playing = "false";
      },
      toggle() {
        if (clip.playing) api_.pause();
        else api_.play();
        return clip.playing;
      },
      isPlaying: () => clip.playing,
      frame: () => (container.dataset.frame === undefined ? null : Number(container.dataset.frame)),
      index: () => clip.lastIndex,
      destroy() {
        clips.delete(clip);
        ro.disconnect();
        for (const v of clip.views) v.dispose();
        if (container.__clip !== clip) return; // a newer clip took the container over
        if (observer) observer.unobserve(container);
        container.replaceChildren();
        for (const k of ["frame", "index", "ready", "loading", "playing"]) delete container.dataset[k];
        delete container.__clip;
      },
    };
    clip.api = api_;
    container.dataset.playing = String(autoplay);

    if (!renderer) {
      const p = document.createElement("p");
      p.className = "clip-message";
      p.textContent = t("player.noWebgl");
      container.replaceChildren(p);
      api_.ready = Promise.reject(new Error("no WebGL"));
      api_.ready.catch(() => {});
      return api_;
    }
    clips.add(clip);
    container.dataset.loading = "true";
    api_.ready = Promise.all(items.map((p) => loadTake(p.capture).then((take) => makeView(take, p)))).then(
      (views) => {
        clip.views = views;
        clip.ready = true;
        clip.dirty = true;
        clip.startedAt = performance.now();
        delete container.dataset.loading;
        container.dataset.ready = "true";
        wake();
      },
      (err) => {
        delete container.dataset.loading;
        const p = document.createElement("p");
        p.className = "clip-message error";
        p.textContent = t("clip.loadError", { error: err.message });
        container.replaceChildren(p);
        if (onError) onError(err);
        throw err;
      },
    );
    api_.ready.catch(() => {});
    return api_;
  }

  return { ok: Boolean(renderer), add, clips };
}

let defaultStage = null;

function stage() {
  if (!defaultStage) defaultStage = createClipStage();
  return defaultStage;
}

/** Play one primitive looped in `container` (the page's shared stage). */
export function playPrimitive(container, primitive, opts = {}) {
  return stage().add(container, [primitive], opts);
}

/** Play primitives one after another in `container`, the whole sequence looped. */
export function playSequence(container, primitives, opts = {}) {
  return stage().add(container, primitives, opts);
}
