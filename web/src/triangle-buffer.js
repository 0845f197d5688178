// The triangle buffer of the view (see view.js): one non-indexed triangle per live face of a
// Replica, each face in a fixed slot (face-slots.js), so that after a frame only the slots of
// changed faces and of faces around moved vertices are rewritten and uploaded (as merged
// ranges; all slots in one range when most vertices moved). Positions are the session's 16-bit
// grid coordinates (dequantized in the vertex shader), normals 16-bit and colours 8-bit
// normalized integers: 15 bytes per corner instead of 36. Needs no WebGL context itself (three.js
// uploads the ranges at the next draw), so it also runs in Node (test/triangle-buffer.test.js).
import * as THREE from "three";
import { FaceSlots, slotRanges } from "./face-slots.js";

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
export function faceNormal(p, a, b, c, out, o) {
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

export class TriangleBuffer {
  // `material`: the view's ShaderMaterial (attributes position, color, faceNormal, bary;
  // uniforms gridOrigin and gridStep). `object` holds the mesh (replaced when the buffer grows).
  constructor(material) {
    this.material = material;
    this.object = new THREE.Group();
    this.geometry = null;
    this.mesh = null;
    this.slots = null;
    this.colourMode = "plain";
    this.replica = null;
    this.vertexStamp = new Uint32Array(0);
    this.stamp = 0;
    // Per update: whether it was a full rewrite, the slots rewritten and the bytes handed to
    // WebGL for upload.
    this.lastUpdate = { full: true, slots: 0, ranges: 0, uploadBytes: 0 };
    this.onChange = () => {};
  }

  setColourMode(mode) {
    this.colourMode = mode;
    if (this.replica) this.rebuild(this.replica);
  }

  // A new buffer with room for 1.5 x `faces` (its contents are written by rebuild).
  allocate(faces) {
    const cap = Math.max(1024, Math.ceil(faces * 1.5));
    if (this.mesh) {
      this.object.remove(this.mesh);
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
    this.object.add(this.mesh);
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
    this.onChange();
  }
}
