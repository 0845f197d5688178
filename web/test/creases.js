// How many vertices of a remesh lie on the input's crease lines (edges of D with a dihedral
// angle above `degrees`): with the skeleton kept (features auto) the bone vertices slide along
// D's creases, without it they rarely sit exactly on one. Meshes as parseObj returns them.
function creaseSegments(d, degrees) {
  const p = d.positions, f = d.faces;
  const normal = (t) => {
    const [a, b, c] = [3 * f[3 * t], 3 * f[3 * t + 1], 3 * f[3 * t + 2]];
    const u = [0, 1, 2].map((k) => p[b + k] - p[a + k]), v = [0, 1, 2].map((k) => p[c + k] - p[a + k]);
    const n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    const l = Math.hypot(...n) || 1;
    return n.map((x) => x / l);
  };
  const edges = new Map();
  for (let t = 0; t < f.length / 3; ++t)
    for (let k = 0; k < 3; ++k) {
      const a = f[3 * t + k], b = f[3 * t + ((k + 1) % 3)];
      const key = a < b ? `${a},${b}` : `${b},${a}`;
      (edges.get(key) ?? edges.set(key, []).get(key)).push(t);
    }
  const cos = Math.cos((degrees * Math.PI) / 180);
  const segments = [];
  for (const [key, ts] of edges) {
    if (ts.length !== 2) continue;
    const [n, m] = [normal(ts[0]), normal(ts[1])];
    if (n[0] * m[0] + n[1] * m[1] + n[2] * m[2] < cos) {
      const [a, b] = key.split(",").map(Number);
      segments.push([p.slice(3 * a, 3 * a + 3), p.slice(3 * b, 3 * b + 3)]);
    }
  }
  return segments;
}

function segmentDistance(x, [a, b]) {
  const ab = [0, 1, 2].map((k) => b[k] - a[k]), ax = [0, 1, 2].map((k) => x[k] - a[k]);
  const t = Math.max(0, Math.min(1, (ab[0] * ax[0] + ab[1] * ax[1] + ab[2] * ax[2]) / (ab[0] ** 2 + ab[1] ** 2 + ab[2] ** 2 || 1)));
  return Math.hypot(...[0, 1, 2].map((k) => x[k] - a[k] - t * ab[k]));
}

// {onCrease, vertices, segments}: remesh vertices within `tolerance` of a crease of D.
export function verticesOnCreases(d, m, { degrees = 40, tolerance }) {
  const segments = creaseSegments(d, degrees);
  let onCrease = 0;
  for (let v = 0; v < m.positions.length / 3; ++v) {
    const x = m.positions.slice(3 * v, 3 * v + 3);
    if (segments.some((s) => segmentDistance(x, s) <= tolerance)) ++onCrease;
  }
  return { onCrease, vertices: m.positions.length / 3, segments: segments.length };
}
