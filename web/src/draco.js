// Draco's WASM decoder (npm draco3d): one module and one Decoder instance, reused for every
// frame. Reads the two payloads of dynremesh.v1 (see proto/dynremesh/v1/remesh.proto): meshes
// with a per-point UINT32 id attribute, and point clouds of INT32x3 grid displacements with ids.
import createDecoderModule from "draco3d/draco_decoder_nodejs.js";

export class CodecError extends Error {}

let draco = null;
let decoder = null;

// `wasmBinary`: the decoder's WASM (the worker fetches it; in Node the module reads its own).
export async function initDraco(wasmBinary) {
  if (draco) return;
  draco = await createDecoderModule(wasmBinary ? { wasmBinary } : {});
  decoder = new draco.Decoder();
}

// The first GENERIC attribute with `components` components of `dataType`, or null.
function genericAttribute(geometry, components, dataType) {
  for (let i = 0; i < geometry.num_attributes(); ++i) {
    const a = decoder.GetAttribute(geometry, i);
    if (a.attribute_type() === draco.GENERIC && a.num_components() === components && a.data_type() === dataType)
      return a;
  }
  return null;
}

// Copies an attribute of every point out of the WASM heap.
function readAttribute(geometry, attribute, dataType, ArrayType, components) {
  const n = geometry.num_points() * components;
  const bytes = n * ArrayType.BYTES_PER_ELEMENT;
  const ptr = draco._malloc(bytes);
  try {
    if (!decoder.GetAttributeDataArrayForAllPoints(geometry, attribute, dataType, bytes, ptr))
      throw new CodecError("Draco: an attribute could not be read");
    return new ArrayType(draco.HEAPU8.buffer, ptr, n).slice();
  } finally {
    draco._free(ptr);
  }
}

function decodeInto(bytes, geometry, isMesh) {
  const status = isMesh
    ? decoder.DecodeArrayToMesh(bytes, bytes.byteLength, geometry)
    : decoder.DecodeArrayToPointCloud(bytes, bytes.byteLength, geometry);
  if (!status.ok()) throw new CodecError(`Draco decoder: ${status.error_msg()}`);
}

// A Draco mesh with ids: {positions: Float32Array(3n), ids: Uint32Array(n), faces: Uint32Array(3f)}.
export function decodeMeshWithIds(bytes) {
  const buffer = new draco.DecoderBuffer();
  buffer.Init(bytes, bytes.byteLength);
  const type = decoder.GetEncodedGeometryType(buffer);
  draco.destroy(buffer);
  if (type !== draco.TRIANGULAR_MESH) throw new CodecError("Draco: faces payload is not a triangle mesh");
  const mesh = new draco.Mesh();
  try {
    decodeInto(bytes, mesh, true);
    const posId = decoder.GetAttributeId(mesh, draco.POSITION);
    if (posId < 0) throw new CodecError("Draco: no 3D positions");
    const pos = decoder.GetAttribute(mesh, posId);
    if (pos.num_components() < 3) throw new CodecError("Draco: no 3D positions");
    const idAttr = genericAttribute(mesh, 1, draco.DT_UINT32);
    if (!idAttr) throw new CodecError("Draco payload has no id attribute");
    const positions = readAttribute(mesh, pos, draco.DT_FLOAT32, Float32Array, 3);
    const ids = readAttribute(mesh, idAttr, draco.DT_UINT32, Uint32Array, 1);
    const nf = mesh.num_faces();
    const bytesF = nf * 12;
    const ptr = draco._malloc(bytesF);
    let faces;
    try {
      decoder.GetTrianglesUInt32Array(mesh, bytesF, ptr);
      faces = new Uint32Array(draco.HEAPU8.buffer, ptr, nf * 3).slice();
    } finally {
      draco._free(ptr);
    }
    const np = mesh.num_points();
    for (let i = 0; i < faces.length; ++i)
      if (faces[i] >= np) throw new CodecError("Draco: corner out of range");
    return { positions, ids, faces };
  } finally {
    draco.destroy(mesh);
  }
}

// A displacement point cloud: {ids: Uint32Array(n), d: Int32Array(3n)}.
export function decodeDisplacements(bytes) {
  const pc = new draco.PointCloud();
  try {
    decodeInto(bytes, pc, false);
    const disp = genericAttribute(pc, 3, draco.DT_INT32);
    const idAttr = genericAttribute(pc, 1, draco.DT_UINT32);
    if (!disp || !idAttr) throw new CodecError("Draco displacement payload lacks its attributes");
    return {
      ids: readAttribute(pc, idAttr, draco.DT_UINT32, Uint32Array, 1),
      d: readAttribute(pc, disp, draco.DT_INT32, Int32Array, 3),
    };
  } finally {
    draco.destroy(pc);
  }
}

// What a glTF file needs to know about a Draco mesh: point and face counts, the POSITION
// attribute's unique id and the bounds of the positions.
export function inspectMesh(bytes) {
  const mesh = new draco.Mesh();
  try {
    decodeInto(bytes, mesh, true);
    const posId = decoder.GetAttributeId(mesh, draco.POSITION);
    if (posId < 0) throw new CodecError("Draco: no 3D positions");
    const pos = decoder.GetAttribute(mesh, posId);
    const p = readAttribute(mesh, pos, draco.DT_FLOAT32, Float32Array, 3);
    const min = [Infinity, Infinity, Infinity];
    const max = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < p.length; i += 3)
      for (let k = 0; k < 3; ++k) {
        min[k] = Math.min(min[k], p[i + k]);
        max[k] = Math.max(max[k], p[i + k]);
      }
    return { numPoints: mesh.num_points(), numFaces: mesh.num_faces(), positionId: pos.unique_id(), min, max };
  } finally {
    draco.destroy(mesh);
  }
}
