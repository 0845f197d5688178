// The three.js view of a Replica, run in the render worker on an OffscreenCanvas: one
// non-indexed triangle buffer (three corners per live face, each face in a fixed slot, see
// face-slots.js), flat shading from per-face normals, and the wireframe drawn in the same pass
// from barycentric coordinates, so a 100k-face mesh is one draw call. After a frame only the
// slots of changed faces and of faces around moved vertices are rewritten and uploaded.
// Positions travel as the session's 16-bit grid coordinates (dequantized in the vertex shader),
// normals as 16-bit and colours as 8-bit normalized integers: 15 bytes per corner instead of 36.
// Colours: plain, triangle quality Q, or vertex valence. The camera is set from outside (the
// page's orbit controls).
import * as THREE from "three";
import { FaceSlots, slotRanges } from "./face-slots.js";

const vertexShader = /* glsl */ `
  uniform vec3 gridOrigin;
  uniform float gridStep;
  attribute vec3 color;
  attribute vec3 bary;
  attribute vec3 faceNormal;
  varying vec3 vColor;
  varying vec3 vBary;
  varying vec3 vNormal;
  void main() {
    vColor = color;
    vBary = bary;
    vNormal = normalMatrix * faceNormal;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(gridOrigin + position * gridStep, 1.0);
  }`;

// Face normals come from the CPU (computed while the buffer is rewritten): with software GL
// (SwiftShader in the headless tests) screen-space derivatives per pixel cost about half the
// frame time on a 100k-face mesh. Only the wireframe uses fwidth, and only when it is on.
const fragmentShader = /* glsl */ `
  uniform float wire;
  varying vec3 vColor;
  varying vec3 vBary;
  varying vec3 vNormal;
  void main() {
    vec3 n = normalize(vNormal);
    if (!gl_FrontFacing) n = -n;  // both sides lit (open meshes)
    // A head light plus a key light from the upper left, so that orientations read apart.
    vec3 key = normalize(vec3(-0.6, 0.7, 0.35));
    float shade = 0.12 + 0.55 * abs(n.z) + 0.4 * max(dot(n, key), 0.0);
    vec3 c = vColor * shade;
    if (wire > 0.5) {
      vec3 w = fwidth(vBary);
      vec3 a = smoothstep(vec3(0.0), w * 0.9, vBary);
      // Lines are a darker shade of the face (colour modes stay readable); on triangles only a
      // few pixels wide they fade out instead of turning the mesh black.
      float fade = 1.0 - 0.85 * smoothstep(0.06, 0.16, max(w.x, max(w.y, w.z)));
      c = mix(c, c * 0.3, fade * (1.0 - min(min(a.x, a.y), a.z)));
    }
    gl_FragColor = vec4(c, 1.0);
  }`;

const BASE = [0.72, 0.74, 0.78].map((c) => Math.round(255 * c));

// Q = (6/sqrt 3) A / (s h): 1 for an equilateral triangle, 0 for a degenerate one.
function triangleQuality(p, a, b, c) {
  const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
  const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
  const wx = p[c] - p[b], wy = p[c + 1] - p[b + 1], wz = p[c + 2] - p[b + 2];
  const cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  const area = 0.5 * Math.sqrt(cx * cx + cy * cy + cz * cz);
  const la = Math.sqrt(ux * ux + uy * uy + uz * uz);
  const lb = Math.sqrt(vx * vx + vy * vy + vz * vz);
  const lc = Math.sqrt(wx * wx + wy * wy + wz * wz);
  const s = 0.5 * (la + lb + lc);
  const h = Math.max(la, lb, lc);
  return s > 0 && h > 0 ? (6 / Math.sqrt(3)) * area / (s * h) : 0;
}

// The unit normal of triangle (a, b, c) as 16-bit normalized integers, written to the three
// corners at out[o..o+8]. Grid coordinates serve as well as positions: the grid is a cube.
function faceNormal(p, a, b, c, out, o) {
  const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
  const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
  let x = uy * vz - uz * vy, y = uz * vx - ux * vz, z = ux * vy - uy * vx;
  const len = Math.sqrt(x * x + y * y + z * z) || 1;
  const k = 32767 / len;
  x = Math.round(x * k); y = Math.round(y * k); z = Math.round(z * k);
  out[o] = out[o + 3] = out[o + 6] = x;
  out[o + 1] = out[o + 4] = out[o + 7] = y;
  out[o + 2] = out[o + 5] = out[o + 8] = z;
}

// Red (Q <= 0.4) through yellow (0.7) to green (Q = 1): remeshed triangles sit between 0.6 and 1.
// As 8-bit normalized values at out[o..o+2].
function ramp(q, out, o) {
  const t = Math.min(1, Math.max(0, (q - 0.4) / 0.6));
  out[o] = 255 * (t < 0.5 ? 0.85 : 0.85 - (t - 0.5) * 1.3);
  out[o + 1] = 255 * (t < 0.5 ? 0.15 + t * 1.4 : 0.85);
  out[o + 2] = 255 * 0.15;
}

// Deviation from the regular valence (6 inside, 4 on the boundary).
const VALENCE_COLOURS = {
  "-3": [0.45, 0.1, 0.55], "-2": [0.2, 0.25, 0.85], "-1": [0.35, 0.65, 0.95], "0": [0.3, 0.75, 0.35],
  "1": [0.95, 0.75, 0.2], "2": [0.9, 0.35, 0.15], "3": [0.7, 0.05, 0.1],
};
for (const k of Object.keys(VALENCE_COLOURS)) VALENCE_COLOURS[k] = VALENCE_COLOURS[k].map((c) => Math.round(255 * c));

// Valence of every vertex id and whether it is on the boundary (a directed edge without its twin).
function valences(r) {
  const faceCount = new Uint32Array(r.vertexBound);
  const directed = new Set();
  const key = (a, b) => a * 4294967296 + b;
  for (const f of r.liveFaces()) {
    const a = r.faces[3 * f], b = r.faces[3 * f + 1], c = r.faces[3 * f + 2];
    ++faceCount[a]; ++faceCount[b]; ++faceCount[c];
    directed.add(key(a, b)); directed.add(key(b, c)); directed.add(key(c, a));
  }
  const boundary = new Uint8Array(r.vertexBound);
  for (const k of directed) {
    const a = Math.floor(k / 4294967296), b = k % 4294967296;
    if (!directed.has(key(b, a))) boundary[a] = boundary[b] = 1;
  }
  // A boundary vertex has one more edge than faces.
  const valence = new Uint32Array(r.vertexBound);
  for (let v = 0; v < r.vertexBound; ++v) valence[v] = faceCount[v] + boundary[v];
  return { valence, boundary };
}

export class MeshView {
  constructor(canvas, width, height) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
    this.renderer.setPixelRatio(1);
    this.renderer.setClearColor(0x1b1e24);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera();
    this.camera.matrixAutoUpdate = false;
    this.camera.matrixWorldAutoUpdate = false;
    this.material = new THREE.ShaderMaterial({
      vertexShader, fragmentShader, side: THREE.DoubleSide,
      // Pushed back a little, so that the overlay's lines on the surface stay visible.
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
      uniforms: { wire: { value: 1 }, gridOrigin: { value: new THREE.Vector3() }, gridStep: { value: 1 } },
    });
    this.geometry = null;
    this.mesh = null;
    this.slots = null;
    this.colourMode = "plain";
    this.replica = null;
    this.vertexStamp = new Uint32Array(0);
    this.stamp = 0;
    this.renderCount = 0;
    // Per update: how many slots were rewritten and the bytes handed to WebGL for upload.
    this.lastUpdate = { full: true, slots: 0, uploadBytes: 0 };
    // Draw time (render + reading back a pixel), measured only while redrawing continuously: that stalls
    // the worker, which is fine when measuring and wasteful otherwise.
    this.drawMs = [];
    // Draw only when something changed (a frame, the camera, the view), unless `continuous`
    // (for measuring the renderer): software GL takes most of a core for a large mesh.
    this.dirty = true;
    this.continuous = false;
    this.resize(width, height);
    const gl = this.renderer.getContext();
    this.pixel = new Uint8Array(4);
    const loop = () => {
      if (this.dirty || this.continuous) {
        this.dirty = false;
        const t0 = performance.now();
        this.renderer.render(this.scene, this.camera);
        if (this.continuous) {
          // finish() does not wait here (Chromium's WebGL in a worker); reading a pixel does.
          gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, this.pixel);
          this.drawMs.push(performance.now() - t0);
        }
        ++this.renderCount;
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  // Edit overlays in model coordinates (Float32Arrays): skeleton bones (segment pairs) and
  // corners, the handle's region of influence and the handle (points), the region ball.
  setOverlay({ bones, corners, roi, handle, ball }) {
    if (this.overlay) {
      this.scene.remove(this.overlay);
      this.overlay.traverse((o) => o.geometry?.dispose());
    }
    const group = new THREE.Group();
    const geo = (a) => new THREE.BufferGeometry().setAttribute("position", new THREE.BufferAttribute(a, 3));
    const points = (a, color, size) => {
      if (a?.length) group.add(new THREE.Points(geo(a), new THREE.PointsMaterial({ color, size, sizeAttenuation: false })));
    };
    if (bones?.length) group.add(new THREE.LineSegments(geo(bones), new THREE.LineBasicMaterial({ color: 0xff8c1a })));
    points(roi, 0x4fc3f7, 3);
    points(handle, 0xff3d6e, 5);
    points(corners, 0xffe14d, 8);
    if (ball) {
      // Three great circles of the region ball.
      const [x, y, z, r] = ball;
      const n = 96;
      const a = new Float32Array(3 * 2 * 3 * n);
      let o = 0;
      for (let c = 0; c < 3; ++c)
        for (let i = 0; i < n; ++i)
          for (const j of [i, i + 1]) {
            const t = (2 * Math.PI * j) / n;
            const u = r * Math.cos(t), v = r * Math.sin(t);
            const p = c === 0 ? [u, v, 0] : c === 1 ? [u, 0, v] : [0, u, v];
            a[o++] = x + p[0]; a[o++] = y + p[1]; a[o++] = z + p[2];
          }
      group.add(new THREE.LineSegments(geo(a), new THREE.LineBasicMaterial({ color: 0x7bd88f })));
    }
    group.traverse((o) => (o.frustumCulled = false));
    this.overlay = group;
    this.scene.add(group);
    this.requestRender();
  }

  // Draws now and counts the pixels of each overlay colour (for the tests: is the overlay seen).
  overlayPixels() {
    this.renderer.render(this.scene, this.camera);
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const want = { bones: [0xff, 0x8c, 0x1a], corners: [0xff, 0xe1, 0x4d], handle: [0xff, 0x3d, 0x6e], roi: [0x4f, 0xc3, 0xf7], ball: [0x7b, 0xd8, 0x8f] };
    const counts = Object.fromEntries(Object.keys(want).map((k) => [k, 0]));
    for (let i = 0; i < px.length; i += 4)
      for (const [k, c] of Object.entries(want))
        if (Math.abs(px[i] - c[0]) < 8 && Math.abs(px[i + 1] - c[1]) < 8 && Math.abs(px[i + 2] - c[2]) < 8) ++counts[k];
    return counts;
  }

  // The distance from model point x to the nearest live M vertex.
  nearestVertexDistance(r, x) {
    const step = r.step(), o = r.quant.origin;
    let best = Infinity;
    for (let v = 0; v < r.vertexBound; ++v) {
      if (!r.has[v]) continue;
      let d = 0;
      for (let k = 0; k < 3; ++k) d += (o[k] + r.q[3 * v + k] * step - x[k]) ** 2;
      best = Math.min(best, d);
    }
    return Math.sqrt(best);
  }

  // M edges whose dihedral angle exceeds `degrees` (a crease the remesh kept shows as many).
  sharpEdges(r, degrees) {
    const normals = new Map();
    const cos = Math.cos((degrees * Math.PI) / 180);
    const p = r.q;
    let sharp = 0;
    const key = (a, b) => (a < b ? a * 4294967296 + b : b * 4294967296 + a);
    for (const f of r.liveFaces()) {
      const v = [r.faces[3 * f], r.faces[3 * f + 1], r.faces[3 * f + 2]];
      const n = new Float64Array(9);
      faceNormal(p, 3 * v[0], 3 * v[1], 3 * v[2], n, 0);
      for (let k = 0; k < 3; ++k) {
        const e = key(v[k], v[(k + 1) % 3]);
        const other = normals.get(e);
        if (!other) normals.set(e, n);
        else if ((other[0] * n[0] + other[1] * n[1] + other[2] * n[2]) / (32767 * 32767) < cos) ++sharp;
      }
    }
    return sharp;
  }

  // The mean draw time since the last call (null when none was measured).
  takeDrawMs() {
    const d = this.drawMs;
    this.drawMs = [];
    return d.length ? d.reduce((a, b) => a + b, 0) / d.length : null;
  }

  // The WebGL implementation (software rendering shows as SwiftShader).
  rendererInfo() {
    const gl = this.renderer.getContext();
    const ext = gl.getExtension("WEBGL_debug_renderer_info");
    return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  }

  requestRender() {
    this.dirty = true;
  }

  resize(width, height) {
    this.renderer.setSize(width, height, false);
    this.requestRender();
  }

  // The camera's world and projection matrices (column-major arrays of 16).
  setCamera(world, projection) {
    const c = this.camera;
    c.matrixWorld.fromArray(world);
    c.matrixWorldInverse.copy(c.matrixWorld).invert();
    c.projectionMatrix.fromArray(projection);
    c.projectionMatrixInverse.copy(c.projectionMatrix).invert();
    this.requestRender();
  }

  setWireframe(on) {
    this.material.uniforms.wire.value = on ? 1 : 0;
    this.requestRender();
  }

  setColourMode(mode) {
    this.colourMode = mode;
    if (this.replica) this.rebuild(this.replica);
  }

  // A new buffer with room for 1.5 x `faces` (its contents are written by rebuild).
  allocate(faces) {
    const cap = Math.max(1024, Math.ceil(faces * 1.5));
    if (this.mesh) {
      this.scene.remove(this.mesh);
      this.geometry.dispose();
    }
    const g = new THREE.BufferGeometry();
    const pos = new THREE.BufferAttribute(new Uint16Array(9 * cap), 3);
    const nrm = new THREE.BufferAttribute(new Int16Array(9 * cap), 3, true);
    const col = new THREE.BufferAttribute(new Uint8Array(9 * cap), 3, true);
    for (const a of [pos, col, nrm]) a.setUsage(THREE.DynamicDrawUsage);
    const bary = new Uint8Array(9 * cap);
    for (let i = 0; i < 9 * cap; i += 9) bary[i] = bary[i + 4] = bary[i + 8] = 1;
    g.setAttribute("position", pos);
    g.setAttribute("color", col);
    g.setAttribute("faceNormal", nrm);
    g.setAttribute("bary", new THREE.BufferAttribute(bary, 3, true));
    // The box never changes within a session; no per-frame bounds computation.
    g.boundingSphere = new THREE.Sphere(new THREE.Vector3(), Infinity);
    this.geometry = g;
    this.pos = pos.array;
    this.col = col.array;
    this.nrm = nrm.array;
    this.mesh = new THREE.Mesh(g, this.material);
    this.mesh.frustumCulled = false;
    this.scene.add(this.mesh);
    this.slots = new FaceSlots(cap);
  }

  // After every applied frame: rewrites what the frame changed (replica.changes), or everything
  // after a keyframe, when the buffer is full or fragmented, and in the valence view (a face's
  // colour there depends on its corners' other faces).
  update(r) {
    const ch = r.changes;
    const t = this.slots;
    if (ch.keyframe || r !== this.replica || !t || r.numFaces > t.capacity || this.colourMode === "valence")
      return this.rebuild(r);
    // A relaxation frame moves most vertices: then every slot is rewritten in one pass and
    // uploaded as one range, cheaper than finding the few faces that kept their place.
    const most = ch.vertices.length > 0.5 * r.numVertices;
    const dirty = [];
    for (const f of ch.removedFaces) {
      const s = t.release(f);
      if (s >= 0) {
        this.clearSlot(s);
        dirty.push(s);
      }
    }
    for (const f of ch.faces) {
      let s = t.slotOf(f);
      if (s < 0) s = t.take(f);
      if (s < 0) return this.rebuild(r);
      if (!most) this.writeSlot(r, s, f);
      dirty.push(s);
    }
    t.trim();
    if (t.fragmented()) return this.rebuild(r);
    if (most) {
      for (let s = 0; s < t.used; ++s) if (t.faceOfSlot[s] >= 0) this.writeSlot(r, s, t.faceOfSlot[s]);
      return this.upload([[0, t.used]], false);
    }
    if (ch.vertices.length) this.rewriteAround(r, ch.vertices, dirty);
    this.upload(slotRanges(dirty), false);
  }

  // Rewrites the slots of every face with a corner among `vertices` (one pass over the slots).
  rewriteAround(r, vertices, dirty) {
    if (this.vertexStamp.length < r.vertexBound) this.vertexStamp = new Uint32Array(Math.max(r.vertexBound, 2 * this.vertexStamp.length));
    const stamp = ++this.stamp;
    const mark = this.vertexStamp;
    for (const v of vertices) mark[v] = stamp;
    const t = this.slots;
    const F = r.faces;
    for (let s = 0; s < t.used; ++s) {
      const f = t.faceOfSlot[s];
      if (f < 0) continue;
      if (mark[F[3 * f]] === stamp || mark[F[3 * f + 1]] === stamp || mark[F[3 * f + 2]] === stamp) {
        this.writeSlot(r, s, f);
        dirty.push(s);
      }
    }
  }

  // Everything from scratch: faces in id order, no holes.
  rebuild(r) {
    if (r !== this.replica || !this.slots || r.numFaces > this.slots.capacity) this.allocate(r.numFaces);
    else this.slots = new FaceSlots(this.slots.capacity);
    this.replica = r;
    const q = r.quant;
    this.material.uniforms.gridOrigin.value.set(q.origin[0], q.origin[1], q.origin[2]);
    this.material.uniforms.gridStep.value = r.step();
    const val = this.colourMode === "valence" ? valences(r) : null;
    for (const f of r.liveFaces()) this.writeSlot(r, this.slots.take(f), f, val);
    this.pos.fill(0, 9 * this.slots.used); // no stale triangles
    this.upload([[0, this.slots.used]], true);
  }

  clearSlot(s) {
    this.pos.fill(0, 9 * s, 9 * s + 9);
  }

  writeSlot(r, s, f, val = null) {
    const p = r.q;
    const { pos, col, nrm } = this;
    const o = 9 * s;
    const a = 3 * r.faces[3 * f], b = 3 * r.faces[3 * f + 1], c = 3 * r.faces[3 * f + 2];
    pos[o] = p[a]; pos[o + 1] = p[a + 1]; pos[o + 2] = p[a + 2];
    pos[o + 3] = p[b]; pos[o + 4] = p[b + 1]; pos[o + 5] = p[b + 2];
    pos[o + 6] = p[c]; pos[o + 7] = p[c + 1]; pos[o + 8] = p[c + 2];
    faceNormal(p, a, b, c, nrm, o);
    if (this.colourMode === "quality") {
      ramp(triangleQuality(p, a, b, c), col, o);
      col[o + 3] = col[o + 6] = col[o]; col[o + 4] = col[o + 7] = col[o + 1]; col[o + 5] = col[o + 8] = col[o + 2];
    } else if (val) {
      for (let k = 0; k < 3; ++k) {
        const v = r.faces[3 * f + k];
        const dev = Math.max(-3, Math.min(3, val.valence[v] - (val.boundary[v] ? 4 : 6)));
        const c3 = VALENCE_COLOURS[dev];
        col[o + 3 * k] = c3[0]; col[o + 3 * k + 1] = c3[1]; col[o + 3 * k + 2] = c3[2];
      }
    } else {
      for (let k = 0; k < 9; k += 3) { col[o + k] = BASE[0]; col[o + k + 1] = BASE[1]; col[o + k + 2] = BASE[2]; }
    }
  }

  // Checks the incrementally kept buffer against the replica (for the tests): every live face in
  // its slot with its corners' grid positions, every other drawn slot degenerate. Returns the
  // number of wrong slots.
  verify(r) {
    const t = this.slots;
    const pos = this.geometry.attributes.position.array;
    let wrong = 0;
    let live = 0;
    for (let s = 0; s < t.used; ++s) {
      const f = t.faceOfSlot[s];
      const o = 9 * s;
      if (f < 0) {
        if (pos.subarray(o, o + 9).some((x) => x !== 0)) ++wrong;
        continue;
      }
      ++live;
      if (!r.hasFace(f) || t.slotOf(f) !== s) { ++wrong; continue; }
      for (let k = 0; k < 9; ++k) if (pos[o + k] !== r.q[3 * r.faces[3 * f + Math.floor(k / 3)] + (k % 3)]) { ++wrong; break; }
    }
    return wrong + Math.abs(live - r.numFaces);
  }

  // Hands the slot ranges to three.js, which uploads them (bufferSubData per range) at the next
  // draw. Ranges add up until then: several frames may be applied between two draws.
  upload(ranges, full) {
    let slots = 0;
    for (const name of ["position", "color", "faceNormal"]) {
      const attr = this.geometry.attributes[name];
      if (full) attr.clearUpdateRanges();
      for (const [a, b] of ranges) if (b > a) attr.addUpdateRange(9 * a, 9 * (b - a));
      attr.needsUpdate = true;
    }
    for (const [a, b] of ranges) slots += b - a;
    this.lastUpdate = { full, slots, ranges: ranges.length, uploadBytes: slots * 3 * 15 };
    this.geometry.setDrawRange(0, 3 * this.slots.used);
    this.requestRender();
  }
}
