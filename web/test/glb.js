// Reads a GLB written by the page: checks the container and the KHR_draco_mesh_compression
// primitive, decodes its Draco buffer with draco3d (the Node build) and returns the counts.
import draco3d from "draco3d";

export async function readGlb(buf) {
  const dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  if (dv.getUint32(0, true) !== 0x46546c67) throw new Error("GLB: bad magic");
  if (dv.getUint32(4, true) !== 2) throw new Error("GLB: not version 2");
  if (dv.getUint32(8, true) !== buf.byteLength) throw new Error("GLB: length disagrees with the file");
  const jsonLen = dv.getUint32(12, true);
  if (dv.getUint32(16, true) !== 0x4e4f534a) throw new Error("GLB: first chunk is not JSON");
  const json = JSON.parse(buf.subarray(20, 20 + jsonLen).toString("utf8"));
  const bin = 20 + jsonLen;
  if (dv.getUint32(bin + 4, true) !== 0x004e4942) throw new Error("GLB: second chunk is not BIN");
  const prim = json.meshes[0].primitives[0];
  const ext = prim.extensions?.KHR_draco_mesh_compression;
  if (!ext || !json.extensionsRequired?.includes("KHR_draco_mesh_compression"))
    throw new Error("GLB: no KHR_draco_mesh_compression primitive");
  const view = json.bufferViews[ext.bufferView];
  const drc = buf.subarray(bin + 8 + (view.byteOffset ?? 0), bin + 8 + (view.byteOffset ?? 0) + view.byteLength);
  const m = await draco3d.createDecoderModule({});
  const decoder = new m.Decoder();
  const mesh = new m.Mesh();
  try {
    const status = decoder.DecodeArrayToMesh(drc, drc.byteLength, mesh);
    if (!status.ok()) throw new Error(`GLB: Draco: ${status.error_msg()}`);
    const pos = decoder.GetAttributeByUniqueId(mesh, ext.attributes.POSITION);
    if (!pos || pos.attribute_type() !== m.POSITION) throw new Error("GLB: POSITION id does not name the Draco positions");
    const faces = mesh.num_faces();
    if (json.accessors[prim.indices].count !== 3 * faces) throw new Error("GLB: index count disagrees with Draco");
    if (json.accessors[prim.attributes.POSITION].count !== mesh.num_points()) throw new Error("GLB: point count disagrees");
    return { faces, points: mesh.num_points() };
  } finally {
    m.destroy(mesh);
    m.destroy(decoder);
  }
}
