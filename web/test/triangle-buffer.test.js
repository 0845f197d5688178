// The view's incremental triangle buffer (src/triangle-buffer.js) on real frames, in Node:
// a session streams MESH (default kitten.off) from a running dynremesh-server; every frame is
// applied to a Replica and to two buffers, one updated incrementally, one rewritten from
// scratch each frame (what the view did before). Asserts that the incremental buffer holds
// every live face with its corners' positions after every frame, also with a region ball set
// halfway (frames then change only the faces inside it, the incremental path proper); prints
// per-frame apply and buffer times and upload sizes of both (figures, not asserted).
//   SERVER_ADDRESS=127.0.0.1:PORT [MESH=../shared/meshes/kitten.off REL=1 FRAMES=16] node test/triangle-buffer.test.js
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { basename } from "node:path";
import * as THREE from "three";
import { Frame_Kind, Remesh } from "../gen/dynremesh/v1/remesh_pb.js";
import { Upstream } from "../gateway/upstream.js";
import { decodeDisplacements, decodeMeshWithIds, initDraco } from "../src/draco.js";
import { Replica } from "../src/replica.js";
import { TriangleBuffer } from "../src/triangle-buffer.js";

const address = process.env.SERVER_ADDRESS;
if (!address) {
  console.error("triangle-buffer.test: set SERVER_ADDRESS");
  process.exit(2);
}
const mesh = process.env.MESH ?? `${process.env.MESH_DIR ?? "../shared/meshes"}/kitten.off`;
const rel = Number(process.env.REL ?? 1);
const frames = Number(process.env.FRAMES ?? 16);

await initDraco();
const upstream = new Upstream(address, Remesh);
const name = basename(mesh);
async function* upload() {
  yield { params: { format: name.split(".").pop(), name, iterations: 400, targets: { choice: { case: "targetEdgeRel", value: rel } } }, data: readFileSync(mesh) };
}
const created = await upstream.clientStream(Remesh.method.createSession, upload());
const ref = { sessionId: created.sessionId, token: created.token };
let seq = 0n;
// Step, not Resume: a converged session would stop sending deltas.
const half = Math.floor(frames / 2);
await upstream.unary(Remesh.method.step, { session: ref, seq: ++seq, count: half });

const replica = new Replica({ decodeMeshWithIds, decodeDisplacements });
const material = () => new THREE.ShaderMaterial({ uniforms: { gridOrigin: { value: new THREE.Vector3() }, gridStep: { value: 1 } } });
const incremental = new TriangleBuffer(material());
const scratch = new TriangleBuffer(material());
const rows = [];
const abort = new AbortController();
const timer = setTimeout(() => abort.abort(), 600000);
let regionAt = -1;
let idle = 0;
try {
  for await (const frame of upstream.serverStream(Remesh.method.attach, { session: ref }, abort.signal)) {
    if (frame.kind === Frame_Kind.HEARTBEAT) {
      if (++idle >= 3) break; // nothing happens any more: reported below
      continue;
    }
    idle = 0;
    let t = performance.now();
    replica.apply(frame);
    const applyMs = performance.now() - t;
    t = performance.now();
    incremental.update(replica);
    const incMs = performance.now() - t;
    t = performance.now();
    scratch.rebuild(replica);
    const fullMs = performance.now() - t;
    assert.equal(incremental.verify(replica), 0, `frame ${frame.frameNumber}: wrong slots in the incremental buffer`);
    rows.push({ frame: Number(frame.frameNumber), faces: replica.numFaces, moved: replica.changes.vertices.length, applyMs, incMs, inc: incremental.lastUpdate, fullMs, full: scratch.lastUpdate });
    if (rows.length === half + 1) {
      // A ball around a live vertex, a tenth of the box across.
      let v = 0;
      while (!replica.hasVertex(v)) ++v;
      const p = [0, 1, 2].map((k) => replica.quant.origin[k] + replica.q[3 * v + k] * replica.step());
      const ball = { x: p[0], y: p[1], z: p[2], radius: 0.1 * replica.quant.range };
      await upstream.unary(Remesh.method.setRegion, { session: ref, seq: ++seq, region: { shape: { case: "ball", value: ball } } });
      // Twice the iterations the remaining frames need: a stream sends the newest picture when
      // its last write completes (server/README.md), so iterations faster than the writes share
      // a frame, and a small region's iterations take a few ms since its focus is its inside
      // (one run of seven came one frame short with exactly enough).
      await upstream.unary(Remesh.method.step, { session: ref, seq: ++seq, count: 2 * (frames - half) });
      regionAt = rows.length;
    }
    if (rows.length >= frames) break;
  }
} finally {
  clearTimeout(timer);
  abort.abort();
  await upstream.unary(Remesh.method.closeSession, { session: ref, seq: ++seq }).catch(() => {});
  upstream.close();
}
assert.ok(rows.length >= frames, `only ${rows.length} frames`);
const partial = rows.slice(regionAt).filter((r) => !r.inc.full && r.inc.slots < 0.5 * r.faces);
assert.ok(partial.length > 0, "with the region set, some frames rewrote only part of the buffer");

console.log(`${name} at ${rel} x mean edge; region ball set after frame ${rows[regionAt - 1].frame}`);
console.log("frame  faces   moved  apply ms | incremental: ms  slots   upload kB | rewrite all: ms  upload kB");
for (const r of rows)
  console.log(`${String(r.frame).padStart(5)} ${String(r.faces).padStart(7)} ${String(r.moved).padStart(7)} ${r.applyMs.toFixed(1).padStart(8)} |` +
    ` ${(r.inc.full ? "full " : "") + r.incMs.toFixed(1).padStart(9)} ${String(r.inc.slots).padStart(7)} ${(r.inc.uploadBytes / 1024).toFixed(0).padStart(10)} |` +
    ` ${r.fullMs.toFixed(1).padStart(15)} ${(r.full.uploadBytes / 1024).toFixed(0).padStart(10)}`);
console.log(`triangle-buffer.test: ok (${rows.length} frames, ${partial.length} partial updates after the region)`);
