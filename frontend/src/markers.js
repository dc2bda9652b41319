/**
 * The marker mapping panel of a C3D capture: the raw marker cloud (three.js, names on
 * hover) with the role points of the assignment drawn over it at the hub's frame; a
 * list per role (choose a marker, or click one in the cloud to give it to the active
 * role); save for this capture (a run starts with it) or as a named map of the lab's.
 * State lives in the hub (`markers`, `markerMap`, `markerRole`); the server only through
 * the actions the page passes in.
 */

import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { bounds } from "./model/motion.js";
import { MAP_ROLES, mapDocument, partCoverage, roleOf, rolePoints, toggleMarker } from "./model/markers.js";
import { t, partName, serverText } from "./i18n.js";

const ROLE_COLOURS = {
  head: 0x7b3fa0,
  chest: 0x1b6e5c,
  root: 0x444444,
  right_hand: 0xb3261e,
  left_hand: 0x1f5fbf,
  right_foot: 0xd2691e,
  left_foot: 0x2a9d8f,
};
const OTHER_ROLE = 0x999999;
const JOINT_COLOURS = {
  right_shoulder: 0xe07a73,
  right_elbow: 0xc9504a,
  left_shoulder: 0x7fa6e0,
  left_elbow: 0x4f7fcc,
  right_knee: 0xe8a36a,
  left_knee: 0x6cc2b8,
};

/** A round point sprite (three.js draws square points otherwise). */
function discTexture() {
  const c = document.createElement("canvas");
  c.width = c.height = 64;
  const g = c.getContext("2d");
  g.beginPath();
  g.arc(32, 32, 28, 0, Math.PI * 2);
  g.fillStyle = "#fff";
  g.fill();
  return new THREE.CanvasTexture(c);
}

function colourHex(role) {
  return ROLE_COLOURS[role] ?? JOINT_COLOURS[role] ?? OTHER_ROLE;
}
const PICK_PX = 10;

export function roleName(role) {
  return t(`role.${role}`);
}

export function createMarkerPanel(els, hub, actions) {
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setClearColor(0xfbfaf7);
  els.viewport.appendChild(renderer.domElement);
  renderer.domElement.setAttribute("aria-hidden", "true");
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 200);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.addEventListener("change", render);
  const grid = new THREE.GridHelper(10, 20, 0xaaaaaa, 0xdddddd);
  scene.add(grid);

  const disc = discTexture();
  const cloudGeom = new THREE.BufferGeometry();
  const cloudColours = [];
  const cloud = new THREE.Points(
    cloudGeom,
    new THREE.PointsMaterial({ size: 9, sizeAttenuation: false, vertexColors: true, map: disc, alphaTest: 0.5 }),
  );
  const roleGeom = new THREE.BufferGeometry();
  const roles = new THREE.Points(
    roleGeom,
    new THREE.PointsMaterial({ size: 18, sizeAttenuation: false, vertexColors: true, map: disc, alphaTest: 0.5 }),
  );
  scene.add(cloud, roles);

  let markers = null;
  let cloudBuf = null;
  let box = null;

  function render() {
    renderer.render(scene, camera);
  }

  function resize() {
    const w = els.viewport.clientWidth || 480;
    const h = els.viewport.clientHeight || 360;
    renderer.setSize(w, h, false);
    renderer.domElement.style.width = "100%";
    renderer.domElement.style.height = "100%";
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  }

  function frontView() {
    if (!box) return;
    const [cx, , cz] = box.center;
    const cy = (box.min[1] + box.max[1]) / 2;
    const d = Math.max(box.size, 0.4) * 1.5;
    camera.position.set(cx + 0.25 * d, cy + 0.3 * d, cz + d);
    controls.target.set(cx, cy, cz);
    controls.update();
  }

  function colourOf(role, dim) {
    const c = new THREE.Color(role ? colourHex(role) : 0x8a8a8a);
    return dim ? c.lerp(new THREE.Color(0xffffff), 0.35) : c;
  }

  function draw() {
    if (!markers) return;
    const f = Math.min(hub.state.frame || 0, markers.nFrames - 1);
    const p = markers.positions;
    const base = f * markers.nMarkers * 3;
    const assignment = hub.state.markerMap || {};
    for (let i = 0; i < markers.nMarkers; i += 1) {
      for (let a = 0; a < 3; a += 1) {
        const v = p[base + i * 3 + a];
        cloudBuf[i * 3 + a] = Number.isFinite(v) ? v : 0;
      }
      const c = colourOf(roleOf(assignment, markers.labels[i]), true);
      cloudColours[i * 3] = c.r;
      cloudColours[i * 3 + 1] = c.g;
      cloudColours[i * 3 + 2] = c.b;
    }
    cloudGeom.attributes.position.needsUpdate = true;
    cloudGeom.attributes.color.array.set(cloudColours);
    cloudGeom.attributes.color.needsUpdate = true;
    const pts = rolePoints(markers, f, assignment).filter((r) => r.position.every(Number.isFinite));
    const rp = new Float32Array(pts.length * 3);
    const rc = new Float32Array(pts.length * 3);
    pts.forEach((r, j) => {
      rp.set(r.position, j * 3);
      const c = colourOf(r.role, false);
      rc.set([c.r, c.g, c.b], j * 3);
    });
    roleGeom.setAttribute("position", new THREE.BufferAttribute(rp, 3));
    roleGeom.setAttribute("color", new THREE.BufferAttribute(rc, 3));
    roleGeom.computeBoundingSphere();
    cloudGeom.computeBoundingSphere();
    render();
  }

  /** Screen position (CSS px in the viewport) of marker i at the shown frame, or null. */
  function screenOf(i) {
    if (!markers) return null;
    const f = Math.min(hub.state.frame || 0, markers.nFrames - 1);
    const k = (f * markers.nMarkers + i) * 3;
    const v = new THREE.Vector3(markers.positions[k], markers.positions[k + 1], markers.positions[k + 2]);
    if (![v.x, v.y, v.z].every(Number.isFinite)) return null;
    v.project(camera);
    const rect = renderer.domElement.getBoundingClientRect();
    return { x: ((v.x + 1) / 2) * rect.width, y: ((1 - v.y) / 2) * rect.height };
  }

  function nearest(ev) {
    if (!markers) return -1;
    const rect = renderer.domElement.getBoundingClientRect();
    const x = ev.clientX - rect.left;
    const y = ev.clientY - rect.top;
    let best = -1;
    let bestD = PICK_PX;
    for (let i = 0; i < markers.nMarkers; i += 1) {
      const s = screenOf(i);
      if (!s) continue;
      const d = Math.hypot(s.x - x, s.y - y);
      if (d < bestD) {
        bestD = d;
        best = i;
      }
    }
    return best;
  }

  renderer.domElement.addEventListener("pointermove", (ev) => {
    const i = nearest(ev);
    if (i < 0) {
      els.tip.hidden = true;
      return;
    }
    const label = markers.labels[i];
    const role = roleOf(hub.state.markerMap || {}, label);
    els.tip.textContent = role ? `${label} → ${roleName(role)}` : label;
    const s = screenOf(i);
    els.tip.style.left = `${s.x + 12}px`;
    els.tip.style.top = `${s.y - 8}px`;
    els.tip.hidden = false;
    els.tip.dataset.label = label;
  });
  renderer.domElement.addEventListener("pointerleave", () => {
    els.tip.hidden = true;
  });
  let downAt = null;
  renderer.domElement.addEventListener("pointerdown", (ev) => {
    downAt = [ev.clientX, ev.clientY];
  });
  renderer.domElement.addEventListener("pointerup", (ev) => {
    // a click, not the end of an orbit drag
    if (!downAt || Math.hypot(ev.clientX - downAt[0], ev.clientY - downAt[1]) > 4) return;
    const i = nearest(ev);
    if (i < 0 || !hub.state.markerRole) return;
    hub.set("markerMap", toggleMarker(hub.state.markerMap, hub.state.markerRole, markers.labels[i]));
  });

  function renderRoles() {
    const assignment = hub.state.markerMap || {};
    const labels = markers ? markers.labels : [];
    els.roles.replaceChildren();
    for (const role of MAP_ROLES) {
      const row = document.createElement("div");
      row.className = "marker-role";
      row.dataset.role = role;
      const radio = document.createElement("input");
      radio.type = "radio";
      radio.name = "marker-role";
      radio.id = `mr-${role}`;
      radio.value = role;
      radio.checked = hub.state.markerRole === role;
      radio.addEventListener("change", () => hub.set("markerRole", role));
      const name = document.createElement("label");
      name.htmlFor = radio.id;
      name.className = "role-name";
      const swatch = document.createElement("span");
      swatch.className = "swatch";
      swatch.style.background = `#${colourHex(role).toString(16).padStart(6, "0")}`;
      name.append(swatch, roleName(role));
      const chips = document.createElement("span");
      chips.className = "chips";
      for (const label of assignment[role] || []) {
        const b = document.createElement("button");
        b.type = "button";
        b.className = "chip";
        b.dataset.label = label;
        b.textContent = `${label} ×`;
        b.setAttribute("aria-label", t("markers.remove", { label, role: roleName(role) }));
        b.addEventListener("click", () => hub.set("markerMap", toggleMarker(hub.state.markerMap, role, label)));
        chips.appendChild(b);
      }
      const add = document.createElement("select");
      add.className = "add-marker";
      add.setAttribute("aria-label", t("markers.addTo", { role: roleName(role) }));
      const none = document.createElement("option");
      none.value = "";
      none.textContent = t("markers.add");
      add.appendChild(none);
      for (const label of labels) {
        if ((assignment[role] || []).includes(label)) continue;
        const o = document.createElement("option");
        o.value = label;
        const other = roleOf(assignment, label);
        o.textContent = other ? `${label} (${roleName(other)})` : label;
        add.appendChild(o);
      }
      add.addEventListener("change", () => {
        if (add.value) hub.set("markerMap", toggleMarker(hub.state.markerMap, role, add.value));
      });
      row.append(radio, name, chips, add);
      els.roles.appendChild(row);
    }
    const { have, missing } = partCoverage(assignment);
    els.coverage.textContent = missing.length
      ? t("markers.coverage", { have: have.map(partName).join(", ") || "—", missing: missing.map(partName).join(", ") })
      : t("markers.coverageAll");
  }

  function showInference(info) {
    els.inferred.replaceChildren();
    if (!info) return;
    const source = document.createElement("p");
    source.className = "meta";
    source.textContent =
      info.source === "inferred"
        ? t("markers.sourceInferred")
        : info.name
          ? t("markers.sourceMap", { name: info.name, source: t(`markers.kind.${info.source}`) })
          : t("markers.sourceNone");
    els.inferred.appendChild(source);
    const inf = info.inference;
    if (!inf) return;
    const list = document.createElement("ul");
    list.className = "assignments mono";
    for (const a of inf.assignments || []) {
      const li = document.createElement("li");
      li.textContent = `${a.marker} → ${roleName(a.role)} (${serverText(a.rule)})`;
      list.appendChild(li);
    }
    for (const u of inf.unused || []) {
      const li = document.createElement("li");
      li.className = "unused";
      li.textContent = `${u.marker}: ${t("markers.unused")} (${serverText(u.reason)})`;
      list.appendChild(li);
    }
    els.inferred.appendChild(list);
    if (info.source === "inferred" && els.inferred.parentElement.tagName === "DETAILS") {
      els.inferred.parentElement.open = true; // the assignment is shown, not hidden
    }
  }

  async function apply() {
    const name = els.name.value.trim() || t("markers.defaultName");
    const doc = mapDocument(hub.state.markerMap, name, t("markers.madeInBrowser"));
    els.status.textContent = t("markers.applying");
    els.apply.disabled = true;
    try {
      const body = await actions.applyMap(doc, els.alsoNamed.checked ? name : null);
      els.status.textContent = t("markers.applied");
      els.panel.dataset.applied = body.new_run.id;
      if (actions.afterApply) await actions.afterApply(body);
    } catch (err) {
      els.status.textContent = err.message;
    } finally {
      els.apply.disabled = false;
    }
  }

  async function saveNamed() {
    const name = els.name.value.trim();
    if (!name) {
      els.status.textContent = t("markers.nameFirst");
      els.name.focus();
      return;
    }
    try {
      const row = await actions.saveNamed(mapDocument(hub.state.markerMap, name, t("markers.madeInBrowser")));
      els.status.textContent = t("markers.savedNamed", { name: row.name });
      els.panel.dataset.savedMap = row.id;
    } catch (err) {
      els.status.textContent = err.message;
    }
  }

  els.apply.addEventListener("click", apply);
  els.saveNamed.addEventListener("click", saveNamed);

  hub.on("markers", (m) => {
    markers = m;
    cloudBuf = new Float32Array(m.nMarkers * 3);
    cloudColours.length = m.nMarkers * 3;
    cloudGeom.setAttribute("position", new THREE.BufferAttribute(cloudBuf, 3));
    cloudGeom.setAttribute("color", new THREE.BufferAttribute(new Float32Array(m.nMarkers * 3), 3));
    box = bounds(m);
    grid.position.set(box.center[0], box.min[1], box.center[2]);
    frontView();
    renderRoles();
    draw();
  });
  hub.on("markerMap", () => {
    renderRoles();
    draw();
  });
  hub.on("markerRole", () => renderRoles());
  hub.on("frame", () => draw());
  hub.on("capture", (c) => showInference(c && c.ingest && c.ingest.extra ? c.ingest.extra.marker_map : null));

  new ResizeObserver(resize).observe(els.viewport);
  resize();
  if (hub.state.capture) showInference(hub.state.capture.ingest && hub.state.capture.ingest.extra ? hub.state.capture.ingest.extra.marker_map : null);
  return {
    screenOf: (label) => (markers ? screenOf(markers.labels.indexOf(label)) : null),
    canvas: renderer.domElement,
  };
}
