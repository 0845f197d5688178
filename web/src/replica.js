// The page's copy of a session's mesh, rebuilt by stable id from Attach frames: a port of
// client/replica.cpp (Replica::apply) and of the quantization in proto/codec/codec.cpp, in the
// same order of operations and with the same checks. Frames come in stream order, the first
// being a keyframe; any inconsistency throws ReplicaError and the replica is then unusable.
import { Frame_Kind } from "../gen/dynremesh/v1/remesh_pb.js";

export class ReplicaError extends Error {}

const NONE = 0xffffffff;

// Rotates a face's corner ids (keeping orientation) so that the smallest comes first.
export function canonical(a, b, c) {
  if (b < a && b < c) return [b, c, a];
  if (c < a && c < b) return [c, a, b];
  return [a, b, c];
}

function grow(array, needed, fill) {
  if (needed <= array.length) return array;
  const next = new array.constructor(Math.max(needed, array.length * 2, 1024));
  next.set(array);
  if (fill !== undefined) next.fill(fill, array.length);
  return next;
}

export class Replica {
  constructor(decoder) {
    this.decoder = decoder; // {decodeMeshWithIds, decodeDisplacements}
    this.reset();
    this.started = false;
  }

  reset() {
    this.q = new Uint16Array(0); // grid positions, 3 per vertex id
    this.has = new Uint8Array(0);
    this.faces = new Uint32Array(0); // canonical corner ids, 3 per face id; NONE = no face
    this.vertexBound = 0;
    this.faceBound = 0;
    this.numVertices = 0;
    this.numFaces = 0;
    this.quant = { origin: [0, 0, 0], range: 1, bits: 16 };
    this.lastFrame = null;
    this.changes = Replica.noChanges(true);
    // M's skeleton as the server last sent it: bone edges as id pairs (flat) and corner ids.
    this.boneEdges = new Uint32Array(0);
    this.corners = new Uint32Array(0);
  }

  // What the last applied frame changed, for the view's incremental update: face ids written
  // (new, or corners changed), face ids removed, vertex ids whose grid position was set, and
  // whether the skeleton was replaced.
  static noChanges(keyframe) {
    return { keyframe, faces: [], removedFaces: [], vertices: [], skeleton: false };
  }

  hasVertex(id) {
    return id < this.vertexBound && this.has[id] === 1;
  }

  hasFace(id) {
    return id < this.faceBound && this.faces[3 * id] !== NONE;
  }

  maxQ() {
    return 2 ** this.quant.bits - 1;
  }

  // codec.cpp Quantization::quantize (in doubles, like the C++).
  quantize(x, i) {
    const maxQ = this.maxQ();
    let t = Math.floor((x - this.quant.origin[i]) * (maxQ / this.quant.range) + 0.5);
    if (!(t >= 0)) t = 0;
    if (t > maxQ) t = maxQ;
    return t;
  }

  // codec.cpp Quantization::dequantize, in float arithmetic like Draco's Dequantizer.
  step() {
    return Math.fround(this.quant.range / this.maxQ());
  }

  // Positions of all vertex ids (dead ones too) as floats, into `out` (grown as needed).
  positions(out) {
    const n = 3 * this.vertexBound;
    if (!out || out.length < n) out = new Float32Array(Math.max(n, 1024));
    const f = Math.fround;
    const delta = this.step();
    const o = this.quant.origin;
    for (let i = 0; i < n; i += 3) {
      out[i] = f(f(this.q[i] * delta) + o[0]);
      out[i + 1] = f(f(this.q[i + 1] * delta) + o[1]);
      out[i + 2] = f(f(this.q[i + 2] * delta) + o[2]);
    }
    return out;
  }

  upsertVertex(id, x, y, z) {
    if (id >= this.vertexBound) {
      this.has = grow(this.has, id + 1, 0);
      this.q = grow(this.q, 3 * (id + 1));
      this.vertexBound = id + 1;
    }
    if (!this.has[id]) ++this.numVertices;
    this.has[id] = 1;
    this.q[3 * id] = this.quantize(x, 0); // exact: the point is on the grid
    this.q[3 * id + 1] = this.quantize(y, 1);
    this.q[3 * id + 2] = this.quantize(z, 2);
    this.changes.vertices.push(id);
  }

  apply(frame) {
    if (frame.kind === Frame_Kind.KEYFRAME) {
      this.reset();
      this.started = true;
      const q = frame.quantization;
      if (!q) throw new ReplicaError("keyframe without quantization");
      this.quant = { origin: [q.originX, q.originY, q.originZ], range: q.range, bits: q.bits };
    } else if (!this.started) {
      throw new ReplicaError("the first frame is not a keyframe");
    } else {
      this.changes = Replica.noChanges(false);
    }
    const p = frame.patch;
    if (p) {
      this.removeFaces(p.removedFaceIds);
      this.removeVertices(p.removedVertexIds);
      this.applyFaces(p, frame);
      this.applyMoves(p);
      if (p.skeleton) this.applySkeleton(p.skeleton);
    }
    if (this.numVertices !== frame.numVertices || this.numFaces !== frame.numFaces)
      throw new ReplicaError(
        `after frame ${frame.frameNumber}: ${this.numVertices} vertices / ${this.numFaces} faces, ` +
          `the server says ${frame.numVertices} / ${frame.numFaces}`,
      );
    this.lastFrame = frame;
  }

  // The skeleton comes whole when it changed (see remesh.proto's SkeletonState).
  applySkeleton(s) {
    if (s.boneEdges.length % 2 !== 0)
      throw new ReplicaError(`skeleton: an odd number of bone edge ids (${s.boneEdges.length})`);
    for (let i = 0; i < s.boneEdges.length; i += 2)
      if (!this.hasVertex(s.boneEdges[i]) || !this.hasVertex(s.boneEdges[i + 1]))
        throw new ReplicaError(`skeleton: bone edge ${i / 2} (${s.boneEdges[i]}, ${s.boneEdges[i + 1]}) names an unknown vertex`);
    for (const v of s.corners)
      if (!this.hasVertex(v)) throw new ReplicaError(`skeleton: corner ${v} is an unknown vertex`);
    this.boneEdges = Uint32Array.from(s.boneEdges);
    this.corners = Uint32Array.from(s.corners);
    this.changes.skeleton = true;
  }

  removeFaces(ids) {
    for (const f of ids) {
      if (!this.hasFace(f)) throw new ReplicaError(`removed face ${f} is unknown`);
      this.faces[3 * f] = NONE;
      --this.numFaces;
      this.changes.removedFaces.push(f);
    }
  }

  removeVertices(ids) {
    for (const v of ids) {
      if (!this.hasVertex(v)) throw new ReplicaError(`removed vertex ${v} is unknown`);
      this.has[v] = 0;
      --this.numVertices;
    }
  }

  applyFaces(p, frame) {
    if (!p.facesDraco || p.facesDraco.length === 0) {
      if (p.faceIdDeltas.length > 0) throw new ReplicaError("face ids without faces");
      return;
    }
    let g;
    try {
      g = this.decoder.decodeMeshWithIds(p.facesDraco);
    } catch (e) {
      throw new ReplicaError(`frame ${frame.frameNumber}: ${e.message}`);
    }
    for (let i = 0; i < g.ids.length; ++i)
      this.upsertVertex(g.ids[i], g.positions[3 * i], g.positions[3 * i + 1], g.positions[3 * i + 2]);
    // Canonical face order: corner ids rotated smallest-first, sorted by that triple.
    const nf = g.faces.length / 3;
    const tris = new Uint32Array(3 * nf);
    for (let i = 0; i < nf; ++i) {
      const t = canonical(g.ids[g.faces[3 * i]], g.ids[g.faces[3 * i + 1]], g.ids[g.faces[3 * i + 2]]);
      tris[3 * i] = t[0];
      tris[3 * i + 1] = t[1];
      tris[3 * i + 2] = t[2];
    }
    const order = new Uint32Array(nf);
    for (let i = 0; i < nf; ++i) order[i] = i;
    order.sort((a, b) => {
      const d0 = tris[3 * a] - tris[3 * b];
      if (d0) return d0;
      const d1 = tris[3 * a + 1] - tris[3 * b + 1];
      return d1 || tris[3 * a + 2] - tris[3 * b + 2];
    });
    if (nf !== p.faceIdDeltas.length)
      throw new ReplicaError(`patch has ${nf} faces but ${p.faceIdDeltas.length} face ids`);
    let next = 0;
    for (let i = 0; i < nf; ++i) {
      next += p.faceIdDeltas[i];
      if (next < 0 || next >= 2 ** 31) throw new ReplicaError("face id out of range");
      if (next >= this.faceBound) {
        this.faces = grow(this.faces, 3 * (next + 1), NONE);
        this.faceBound = next + 1;
      }
      if (this.faces[3 * next] === NONE) ++this.numFaces;
      const t = 3 * order[i];
      this.faces[3 * next] = tris[t];
      this.faces[3 * next + 1] = tris[t + 1];
      this.faces[3 * next + 2] = tris[t + 2];
      this.changes.faces.push(next);
    }
  }

  applyMoves(p) {
    if (!p.movedDraco || p.movedDraco.length === 0) return;
    const { ids, d } = this.decoder.decodeDisplacements(p.movedDraco);
    if (ids.length !== p.numMoved) throw new ReplicaError("moved point count disagrees");
    const maxQ = this.maxQ();
    for (let i = 0; i < ids.length; ++i) {
      const id = ids[i];
      if (!this.hasVertex(id)) throw new ReplicaError(`moved vertex ${id} is unknown`);
      for (let k = 0; k < 3; ++k) {
        const v = this.q[3 * id + k] + d[3 * i + k];
        if (v < 0 || v > maxQ) throw new ReplicaError(`moved vertex ${id} leaves the box`);
        this.q[3 * id + k] = v;
      }
      this.changes.vertices.push(id);
    }
  }

  // Live faces as corner ids, in face-id order (what to_mesh() writes).
  *liveFaces() {
    for (let f = 0; f < this.faceBound; ++f) if (this.faces[3 * f] !== NONE) yield f;
  }

  // A compact OBJ (ids renumbered in id order), like Replica::to_mesh() + write.
  toObj() {
    const pos = this.positions();
    const index = new Int32Array(this.vertexBound).fill(-1);
    const lines = [];
    let n = 0;
    for (let v = 0; v < this.vertexBound; ++v)
      if (this.has[v]) {
        index[v] = ++n;
        lines.push(`v ${pos[3 * v]} ${pos[3 * v + 1]} ${pos[3 * v + 2]}`);
      }
    for (const f of this.liveFaces())
      lines.push(`f ${index[this.faces[3 * f]]} ${index[this.faces[3 * f + 1]]} ${index[this.faces[3 * f + 2]]}`);
    return lines.join("\n") + "\n";
  }
}
