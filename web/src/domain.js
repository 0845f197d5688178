// The page's copy of the input mesh D, which the skeleton, region and handle edits address by
// vertex index (in the order of the uploaded file, see EditSkeletonRequest and
// TransformHandleRequest in proto/dynremesh/v1/remesh.proto). Read from the uploaded bytes; OBJ
// and OFF only (PLY and STL indices would need the server's loaders ported: those sessions get
// no picking tools, and the page says so). Picking casts a ray against D's triangles (the
// remesh M floats on D, so the hit is where the user clicked).

export class DomainError extends Error {}

function parseObj(text) {
  const pos = [];
  const tris = [];
  for (const line of text.split("\n")) {
    const t = line.trim().split(/\s+/);
    if (t[0] === "v") pos.push(+t[1], +t[2], +t[3]);
    else if (t[0] === "f") {
      const n = pos.length / 3;
      const idx = t.slice(1).map((s) => {
        const i = parseInt(s, 10);
        return i < 0 ? n + i : i - 1;
      });
      for (let k = 1; k + 1 < idx.length; ++k) tris.push(idx[0], idx[k], idx[k + 1]);
    }
  }
  return { pos, tris };
}

function parseOff(text) {
  const tok = text.replace(/#[^\n]*/g, "").split(/\s+/).filter(Boolean);
  if (!/OFF$/.test(tok[0])) throw new DomainError("not an OFF file");
  let i = 1;
  const nv = +tok[i++], nf = +tok[i++];
  i++;
  const pos = new Array(3 * nv);
  for (let k = 0; k < 3 * nv; ++k) pos[k] = +tok[i++];
  const tris = [];
  for (let f = 0; f < nf; ++f) {
    const n = +tok[i++];
    const idx = tok.slice(i, i + n).map(Number);
    i += n;
    for (let k = 1; k + 1 < n; ++k) tris.push(idx[0], idx[k], idx[k + 1]);
  }
  return { pos, tris };
}

export class Domain {
  // `format` as in SessionParams; null when the page cannot read that format.
  static parse(format, bytes) {
    const text = new TextDecoder().decode(bytes);
    const raw = format === "obj" ? parseObj(text) : format === "off" ? parseOff(text) : null;
    return raw && new Domain(new Float64Array(raw.pos), new Uint32Array(raw.tris));
  }

  constructor(positions, tris) {
    this.positions = positions;
    this.tris = tris;
    this.numVertices = positions.length / 3;
  }

  point(v) {
    const p = this.positions;
    return [p[3 * v], p[3 * v + 1], p[3 * v + 2]];
  }

  // The nearest hit of the ray o + t d on D: {tri, t, point}, or null (Moeller-Trumbore).
  raycast(o, d) {
    const p = this.positions, T = this.tris;
    let best = null;
    for (let f = 0; f < T.length / 3; ++f) {
      const a = 3 * T[3 * f], b = 3 * T[3 * f + 1], c = 3 * T[3 * f + 2];
      const e1x = p[b] - p[a], e1y = p[b + 1] - p[a + 1], e1z = p[b + 2] - p[a + 2];
      const e2x = p[c] - p[a], e2y = p[c + 1] - p[a + 1], e2z = p[c + 2] - p[a + 2];
      const hx = d[1] * e2z - d[2] * e2y, hy = d[2] * e2x - d[0] * e2z, hz = d[0] * e2y - d[1] * e2x;
      const det = e1x * hx + e1y * hy + e1z * hz;
      if (Math.abs(det) < 1e-30) continue;
      const inv = 1 / det;
      const sx = o[0] - p[a], sy = o[1] - p[a + 1], sz = o[2] - p[a + 2];
      const u = inv * (sx * hx + sy * hy + sz * hz);
      if (u < 0 || u > 1) continue;
      const qx = sy * e1z - sz * e1y, qy = sz * e1x - sx * e1z, qz = sx * e1y - sy * e1x;
      const v = inv * (d[0] * qx + d[1] * qy + d[2] * qz);
      if (v < 0 || u + v > 1) continue;
      const t = inv * (e2x * qx + e2y * qy + e2z * qz);
      if (t > 0 && (!best || t < best.t)) best = { tri: f, t };
    }
    if (best) best.point = [0, 1, 2].map((k) => o[k] + best.t * d[k]);
    return best;
  }

  corners(tri) {
    return [this.tris[3 * tri], this.tris[3 * tri + 1], this.tris[3 * tri + 2]];
  }

  // The corner of triangle `tri` nearest to `x`.
  nearestVertex(tri, x) {
    let best = -1, bd = Infinity;
    for (const v of this.corners(tri)) {
      const d = dist2(this.point(v), x);
      if (d < bd) [best, bd] = [v, d];
    }
    return best;
  }

  // The edge of triangle `tri` nearest to `x`, as [a, b] with a < b.
  nearestEdge(tri, x) {
    const c = this.corners(tri);
    let best = null, bd = Infinity;
    for (let k = 0; k < 3; ++k) {
      const a = c[k], b = c[(k + 1) % 3];
      const d = segmentDist2(x, this.point(a), this.point(b));
      if (d < bd) [best, bd] = [a < b ? [a, b] : [b, a], d];
    }
    return best;
  }

  // D vertex indices within `radius` of `centre`.
  verticesInBall(centre, radius) {
    const out = [];
    const r2 = radius * radius;
    for (let v = 0; v < this.numVertices; ++v) if (dist2(this.point(v), centre) <= r2) out.push(v);
    return out;
  }

  // The bounding box diagonal (radii are given as a share of it).
  diagonal() {
    const p = this.positions;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < p.length; i += 3)
      for (let k = 0; k < 3; ++k) {
        lo[k] = Math.min(lo[k], p[i + k]);
        hi[k] = Math.max(hi[k], p[i + k]);
      }
    return Math.sqrt(dist2(lo, hi));
  }

  // Moves vertices by a row-major 4x4 affine transform applied to `rest` (their rest positions),
  // mirroring what the server does to the handle.
  transform(vertices, rest, m) {
    vertices.forEach((v, i) => {
      const [x, y, z] = rest[i];
      for (let k = 0; k < 3; ++k) this.positions[3 * v + k] = m[4 * k] * x + m[4 * k + 1] * y + m[4 * k + 2] * z + m[4 * k + 3];
    });
  }
}

function dist2(a, b) {
  return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2;
}

function segmentDist2(x, a, b) {
  const ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  const ax = [x[0] - a[0], x[1] - a[1], x[2] - a[2]];
  const len2 = ab[0] ** 2 + ab[1] ** 2 + ab[2] ** 2 || 1;
  const t = Math.max(0, Math.min(1, (ab[0] * ax[0] + ab[1] * ax[1] + ab[2] * ax[2]) / len2));
  return dist2(x, [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]]);
}
