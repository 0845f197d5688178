// A binary glTF 2.0 file (GLB) around a Draco mesh, with KHR_draco_mesh_compression: the Draco
// bytes (the server's GetSnapshot in SNAPSHOT_FORMAT_DRACO) are the only buffer; the accessors
// describe the decoded data (counts, bounds), as the extension requires.
import { inspectMesh } from "./draco.js";

const GLB_MAGIC = 0x46546c67; // "glTF"
const CHUNK_JSON = 0x4e4f534a;
const CHUNK_BIN = 0x004e4942;
const FLOAT = 5126;
const UNSIGNED_INT = 5125;
const TRIANGLES = 4;

const pad4 = (n) => (n + 3) & ~3;

export function dracoToGlb(drc, name = "dynremesh") {
  const info = inspectMesh(drc);
  const ext = "KHR_draco_mesh_compression";
  const json = {
    asset: { version: "2.0", generator: "dynremesh web" },
    extensionsUsed: [ext],
    extensionsRequired: [ext],
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes: [{ mesh: 0, name }],
    meshes: [{
      name,
      primitives: [{
        attributes: { POSITION: 0 },
        indices: 1,
        mode: TRIANGLES,
        extensions: { [ext]: { bufferView: 0, attributes: { POSITION: info.positionId } } },
      }],
    }],
    accessors: [
      { componentType: FLOAT, count: info.numPoints, type: "VEC3", min: info.min, max: info.max },
      { componentType: UNSIGNED_INT, count: 3 * info.numFaces, type: "SCALAR" },
    ],
    bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: drc.byteLength }],
    buffers: [{ byteLength: pad4(drc.byteLength) }],
  };
  const jsonBytes = new TextEncoder().encode(JSON.stringify(json));
  const jsonLen = pad4(jsonBytes.length);
  const binLen = pad4(drc.byteLength);
  const total = 12 + 8 + jsonLen + 8 + binLen;
  const out = new Uint8Array(total);
  const dv = new DataView(out.buffer);
  dv.setUint32(0, GLB_MAGIC, true);
  dv.setUint32(4, 2, true);
  dv.setUint32(8, total, true);
  dv.setUint32(12, jsonLen, true);
  dv.setUint32(16, CHUNK_JSON, true);
  out.set(jsonBytes, 20);
  out.fill(0x20, 20 + jsonBytes.length, 20 + jsonLen); // JSON is padded with spaces
  const bin = 20 + jsonLen;
  dv.setUint32(bin, binLen, true);
  dv.setUint32(bin + 4, CHUNK_BIN, true);
  out.set(drc, bin + 8);
  return { glb: out, faces: info.numFaces };
}
