// The page's side of the view: the canvas (handed to the render worker as an OffscreenCanvas),
// the orbit camera (kept here, where the pointer events are; its matrices go to the worker) and
// the messages to and from the worker.
//   to the worker:   init, resize, camera, reset, frame {bytes}, mode, obj {id}, glb {id, drc}
//   from the worker: ready, applied {numFaces, numVertices, applyMs, bufferMs, full, slots,
//                    ranges, uploadBytes}, error, renders {count, drawMs}, reply
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

export class Viewport {
  constructor(canvas, { onApplied, onError }) {
    this.canvas = canvas;
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener("change", () => this.sendCamera());
    this.worker = new Worker(new URL("./render-worker.js", import.meta.url), { type: "module" });
    this.renderCount = 0;
    this.drawMs = null; // mean render + finish time, measured while redrawing every frame
    this.renderer = "";
    this.pending = new Map();
    this.nextId = 1;
    this.generation = 0;
    this.inFlight = 0; // frames posted to the worker and not yet applied
    this.waiters = [];
    this.onApplied = onApplied;
    this.onError = onError;
    this.ready = new Promise((resolve) => (this.resolveReady = resolve));
    this.worker.onmessage = (e) => this.receive(e.data);
    this.worker.onerror = (e) => onError(`render worker: ${e.message}`);
    const { width, height } = this.size();
    const offscreen = canvas.transferControlToOffscreen();
    this.worker.postMessage({ type: "init", canvas: offscreen, width, height }, [offscreen]);
    this.resize();
    new ResizeObserver(() => this.resize()).observe(canvas);
  }

  size() {
    return { width: this.canvas.clientWidth || 800, height: this.canvas.clientHeight || 600 };
  }

  receive(m) {
    if (m.type === "ready") {
      this.renderer = m.renderer;
      this.resolveReady();
    } else if (m.generation !== undefined && m.generation !== this.generation) {
      // an answer about a previous session
    } else if (m.type === "applied") {
      this.settled();
      this.onApplied(m);
    } else if (m.type === "error" && m.frameNumber !== undefined) {
      this.settled();
      this.onError(`The page could not apply frame ${m.frameNumber}: ${m.message}`);
    }
    else if (m.type === "error") this.onError(m.message);
    else if (m.type === "renders") {
      this.renderCount = m.count;
      if (m.drawMs !== null) this.drawMs = m.drawMs;
    }
    else if (m.type === "reply") {
      const p = this.pending.get(m.id);
      this.pending.delete(m.id);
      if (m.error) p.reject(new Error(m.error));
      else p.resolve(m.value);
    }
  }

  request(type, fields = {}, transfer = []) {
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker.postMessage({ type, id, ...fields }, transfer);
    });
  }

  resize() {
    const { width, height } = this.size();
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.worker.postMessage({ type: "resize", width, height });
    this.sendCamera();
  }

  sendCamera() {
    this.camera.updateMatrixWorld();
    this.worker.postMessage({
      type: "camera",
      world: this.camera.matrixWorld.toArray(),
      projection: this.camera.projectionMatrix.toArray(),
    });
  }

  // Looks at a session's quantization box (the mesh's bounding cube grown by 5 %).
  frameBox(q) {
    const h = q.range / 2;
    const centre = new THREE.Vector3(q.originX + h, q.originY + h, q.originZ + h);
    const radius = (h * Math.sqrt(3)) / 1.1;
    const dist = radius / Math.sin((this.camera.fov * Math.PI) / 360);
    this.camera.near = dist / 100;
    this.camera.far = dist * 10;
    this.camera.position.copy(centre).add(new THREE.Vector3(0.45, 0.35, 1).normalize().multiplyScalar(dist * 0.8));
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.controls.update();
    this.sendCamera();
  }

  settled() {
    this.inFlight = Math.max(0, this.inFlight - 1);
    const ready = this.waiters.filter((w) => this.inFlight < w.max);
    this.waiters = this.waiters.filter((w) => this.inFlight >= w.max);
    for (const w of ready) w.resolve();
  }

  // Resolves once fewer than `max` frames wait in the worker. The Attach loop waits on it, so
  // a page that cannot keep up reads its stream more slowly and the server, whose deltas are
  // per subscriber, sends it fewer and larger ones instead of the page queueing them.
  below(max) {
    if (this.inFlight < max) return Promise.resolve();
    return new Promise((resolve) => this.waiters.push({ max, resolve }));
  }

  reset() {
    this.inFlight = 0;
    for (const w of this.waiters) w.resolve();
    this.waiters = [];
    this.worker.postMessage({ type: "reset", generation: ++this.generation });
  }

  // A frame's protobuf bytes (transferred).
  frame(bytes) {
    ++this.inFlight;
    const own = bytes.byteOffset === 0 && bytes.byteLength === bytes.buffer.byteLength ? bytes : bytes.slice();
    this.worker.postMessage({ type: "frame", bytes: own.buffer }, [own.buffer]);
  }

  // Edit overlays (see MeshView.setOverlay); the arrays are transferred.
  overlay(o) {
    const transfer = ["bones", "corners", "roi", "handle"].map((k) => o[k]?.buffer).filter(Boolean);
    this.worker.postMessage({ type: "overlay", ...o }, transfer);
  }

  // A pick ray through the canvas point (clientX, clientY): {origin, direction} as arrays.
  ray(clientX, clientY) {
    const r = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    const caster = new THREE.Raycaster();
    caster.setFromCamera(ndc, this.camera);
    return { origin: caster.ray.origin.toArray(), direction: caster.ray.direction.toArray() };
  }

  // The client pixel position of model point p.
  project(p) {
    const r = this.canvas.getBoundingClientRect();
    const v = new THREE.Vector3(...p).project(this.camera);
    return { x: r.left + ((v.x + 1) / 2) * r.width, y: r.top + ((1 - v.y) / 2) * r.height };
  }

  // World units per CSS pixel at the distance of `point` (for dragging in the view plane),
  // and the camera's right and up axes.
  dragFrame(point) {
    const r = this.canvas.getBoundingClientRect();
    const dist = this.camera.position.distanceTo(new THREE.Vector3(...point));
    const perPixel = (2 * dist * Math.tan((this.camera.fov * Math.PI) / 360)) / r.height;
    const right = new THREE.Vector3().setFromMatrixColumn(this.camera.matrixWorld, 0);
    const up = new THREE.Vector3().setFromMatrixColumn(this.camera.matrixWorld, 1);
    return { perPixel, right: right.toArray(), up: up.toArray() };
  }

  mode(colour, wire, continuous) {
    this.worker.postMessage({ type: "mode", colour, wire, continuous });
  }
}
