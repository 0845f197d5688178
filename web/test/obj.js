// A strict little OBJ reader for the tests (v and triangular f lines only, 1-based indices).
export function parseObj(text) {
  const positions = [];
  const faces = [];
  let line = 0;
  for (const raw of text.split("\n")) {
    ++line;
    const t = raw.trim().split(/\s+/);
    if (t[0] === "v") {
      if (t.length < 4) throw new Error(`OBJ line ${line}: short vertex`);
      for (let k = 1; k <= 3; ++k) {
        const x = Number(t[k]);
        if (!Number.isFinite(x)) throw new Error(`OBJ line ${line}: bad coordinate ${t[k]}`);
        positions.push(x);
      }
    } else if (t[0] === "f") {
      if (t.length !== 4) throw new Error(`OBJ line ${line}: not a triangle`);
      for (let k = 1; k <= 3; ++k) faces.push(Number(t[k].split("/")[0]) - 1);
    }
  }
  const nv = positions.length / 3;
  for (const i of faces) if (!(Number.isInteger(i) && i >= 0 && i < nv)) throw new Error(`OBJ: face index ${i + 1} out of range`);
  if (!faces.length) throw new Error("OBJ: no faces");
  return { positions, faces };
}

// Largest per-axis difference of two vertex lists of the same length.
export function comparePositions(a, b) {
  if (a.positions.length !== b.positions.length)
    throw new Error(`vertex counts differ: ${a.positions.length / 3} vs ${b.positions.length / 3}`);
  let max = 0;
  for (let i = 0; i < a.positions.length; ++i) max = Math.max(max, Math.abs(a.positions[i] - b.positions[i]));
  return max;
}

// The faces as a sorted list of canonical triples (smallest index first, orientation kept), so
// that two writers' face order and corner rotation do not matter.
export function canonicalFaces(m) {
  const out = [];
  for (let i = 0; i < m.faces.length; i += 3) {
    const [a, b, c] = [m.faces[i], m.faces[i + 1], m.faces[i + 2]];
    out.push(b < a && b < c ? [b, c, a] : c < a && c < b ? [c, a, b] : [a, b, c]);
  }
  return out.sort((x, y) => x[0] - y[0] || x[1] - y[1] || x[2] - y[2]).map((t) => t.join(" "));
}
