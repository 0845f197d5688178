// Which triangle of the view's buffer holds which face: faces keep their slot while they live,
// so a frame rewrites only the slots of the faces it changed. A removed face's slot becomes a
// hole (a degenerate triangle until a new face takes it); trailing holes shrink the draw range.
export class FaceSlots {
  constructor(capacity) {
    this.capacity = capacity;
    this.faceOfSlot = new Int32Array(capacity).fill(-1);
    this.slotOfFace = new Int32Array(1024).fill(-1);
    this.used = 0; // slots [0, used) are drawn
    this.live = 0;
    this.holes = []; // freed slots below `used` (may hold stale entries, checked when taken)
  }

  slotOf(face) {
    return face < this.slotOfFace.length ? this.slotOfFace[face] : -1;
  }

  // A slot for a new face, or -1 when the buffer is full.
  take(face) {
    let s = -1;
    while (this.holes.length) {
      const h = this.holes.pop();
      if (h < this.used && this.faceOfSlot[h] === -1) {
        s = h;
        break;
      }
    }
    if (s < 0) {
      if (this.used >= this.capacity) return -1;
      s = this.used++;
    }
    if (face >= this.slotOfFace.length) {
      const grown = new Int32Array(Math.max(face + 1, 2 * this.slotOfFace.length)).fill(-1);
      grown.set(this.slotOfFace);
      this.slotOfFace = grown;
    }
    this.faceOfSlot[s] = face;
    this.slotOfFace[face] = s;
    ++this.live;
    return s;
  }

  // Frees a face's slot; returns it (or -1 if the face had none).
  release(face) {
    const s = this.slotOf(face);
    if (s < 0) return -1;
    this.slotOfFace[face] = -1;
    this.faceOfSlot[s] = -1;
    --this.live;
    this.holes.push(s);
    return s;
  }

  // Drops trailing holes from the draw range; keeps the hole list from filling with stale ones.
  trim() {
    while (this.used > 0 && this.faceOfSlot[this.used - 1] === -1) --this.used;
    if (this.holes.length > 2 * (this.used - this.live) + 1024)
      this.holes = this.holes.filter((h) => h < this.used && this.faceOfSlot[h] === -1);
  }

  // Holes are cheap (a degenerate triangle each) but not free; past this a full rewrite compacts.
  fragmented() {
    return this.used > 4096 && this.live < 0.6 * this.used;
  }
}

// Sorted, merged slot ranges [start, end) covering `dirty` (slot numbers, any order), joining
// ranges less than `gap` apart: one bufferSubData per range, so a few larger ones beat many tiny.
export function slotRanges(dirty, gap = 32) {
  if (dirty.length === 0) return [];
  const s = Int32Array.from(dirty).sort();
  const ranges = [];
  let start = s[0];
  let end = s[0] + 1;
  for (let i = 1; i < s.length; ++i) {
    if (s[i] < end) continue;
    if (s[i] - end < gap) end = s[i] + 1;
    else {
      ranges.push([start, end]);
      start = s[i];
      end = s[i] + 1;
    }
  }
  ranges.push([start, end]);
  return ranges;
}
