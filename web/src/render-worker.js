// The render worker: owns the replica, Draco's decoder and the three.js view (on the page's
// canvas, transferred as an OffscreenCanvas), so that decoding, applying frames and drawing a
// large mesh with software GL never hold up the page's controls. Messages: see viewport.js.
import { fromBinary } from "@bufbuild/protobuf";
import { FrameSchema } from "../gen/dynremesh/v1/remesh_pb.js";
import wasmUrl from "draco3d/draco_decoder.wasm?url";
import { decodeDisplacements, decodeMeshWithIds, initDraco } from "./draco.js";
import { dracoToGlb } from "./gltf.js";
import { Replica } from "./replica.js";
import { MeshView } from "./view.js";

let view = null;
let replica = null;
let generation = 0; // of the session, echoed so that the page can drop a previous session's answers
const newReplica = () => new Replica({ decodeMeshWithIds, decodeDisplacements });

function applyFrame(bytes) {
  const t0 = performance.now();
  const frame = fromBinary(FrameSchema, new Uint8Array(bytes));
  try {
    replica.apply(frame);
  } catch (e) {
    replica = null; // unusable until the next session
    postMessage({ type: "error", generation, frameNumber: String(frame.frameNumber), message: e.message });
    return;
  }
  const t1 = performance.now();
  view.update(replica);
  postMessage({
    type: "applied",
    generation,
    numFaces: replica.numFaces,
    numVertices: replica.numVertices,
    applyMs: t1 - t0, // protobuf + Draco decoding and the replica
    bufferMs: performance.now() - t1, // rewriting the view's buffer (the upload happens at the draw)
    ...view.lastUpdate,
  });
}

const handlers = {
  async init(m) {
    await initDraco(await (await fetch(wasmUrl)).arrayBuffer());
    view = new MeshView(m.canvas, m.width, m.height);
    setInterval(() => postMessage({ type: "renders", count: view.renderCount, drawMs: view.takeDrawMs() }), 500);
    postMessage({ type: "ready", renderer: view.rendererInfo() });
  },
  resize: (m) => view.resize(m.width, m.height),
  camera: (m) => view.setCamera(m.world, m.projection),
  reset(m) {
    generation = m.generation;
    replica = newReplica();
    view.setOverlay({});
    view.setServerSkeleton(replica);
  },
  frame(m) {
    if (replica) applyFrame(m.bytes);
    else postMessage({ type: "error", generation, frameNumber: "?", message: "the replica failed on an earlier frame" });
  },
  mode(m) {
    view.setWireframe(m.wire);
    view.continuous = m.continuous;
    if (m.colour !== view.colourMode) view.setColourMode(m.colour);
  },
  overlay: (m) => view.setOverlay(m),
  overlayPixels(m) {
    postMessage({ type: "reply", id: m.id, value: view.overlayPixels() });
  },
  nearest(m) {
    postMessage({ type: "reply", id: m.id, value: replica ? view.nearestVertexDistance(replica, m.point) : -1 });
  },
  sharpEdges(m) {
    postMessage({ type: "reply", id: m.id, value: replica ? view.sharpEdges(replica, m.degrees) : -1 });
  },
  verifyView(m) {
    postMessage({ type: "reply", id: m.id, value: replica && view.replica === replica ? view.verify(replica) : -1 });
  },
  obj(m) {
    postMessage({
      type: "reply", id: m.id,
      value: replica && { text: replica.toObj(), halfStep: replica.step() / 2, quant: replica.quant },
    });
  },
  glb(m) {
    try {
      const { glb } = dracoToGlb(new Uint8Array(m.drc), m.name);
      postMessage({ type: "reply", id: m.id, value: glb }, [glb.buffer]);
    } catch (e) {
      postMessage({ type: "reply", id: m.id, error: e.message });
    }
  },
};

// One message at a time, in order (frames must be applied in stream order).
let queue = Promise.resolve();
self.onmessage = (e) => {
  queue = queue.then(() => handlers[e.data.type](e.data)).catch((err) => {
    postMessage({ type: "error", message: `render worker: ${err.message}` });
  });
};
