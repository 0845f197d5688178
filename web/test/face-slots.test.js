// FaceSlots and slotRanges (src/face-slots.js) without a browser: random add/remove sequences
// keep every live face in exactly one slot below the draw range, holes are reused, trailing
// holes leave the draw range; ranges cover exactly the dirty slots' span, merged across gaps.
//   node test/face-slots.test.js
import assert from "node:assert/strict";
import { FaceSlots, slotRanges } from "../src/face-slots.js";

function rng(seed) {
  let s = seed >>> 0;
  return () => ((s = (s * 1664525 + 1013904223) >>> 0) / 4294967296);
}

function check(slots, live) {
  assert.equal(slots.live, live.size);
  const seen = new Set();
  for (let s = 0; s < slots.used; ++s) {
    const f = slots.faceOfSlot[s];
    if (f < 0) continue;
    assert.ok(live.has(f), `slot ${s} holds dead face ${f}`);
    assert.equal(slots.slotOf(f), s);
    seen.add(f);
  }
  assert.equal(seen.size, live.size, "every live face has a slot below `used`");
  if (slots.used > 0) assert.ok(slots.faceOfSlot[slots.used - 1] >= 0, "no trailing hole");
}

const random = rng(7);
const slots = new FaceSlots(5000);
const live = new Set();
let nextId = 0;
let maxUsed = 0;
for (let round = 0; round < 200; ++round) {
  // Grow early, then churn (splits and collapses: removals and new ids), then shrink.
  const adds = round < 50 ? 60 : round < 150 ? 20 : 0;
  const removes = round < 50 ? 10 : round < 150 ? 20 : 25;
  for (let i = 0; i < removes && live.size; ++i) {
    const f = [...live][Math.floor(random() * live.size)];
    live.delete(f);
    assert.ok(slots.release(f) >= 0);
  }
  for (let i = 0; i < adds; ++i) {
    const f = nextId++;
    assert.ok(slots.take(f) >= 0, "room left");
    live.add(f);
  }
  slots.trim();
  check(slots, live);
  maxUsed = Math.max(maxUsed, slots.used);
}
assert.ok(maxUsed < 2600, `holes were reused: at most ${maxUsed} slots for ${nextId} ids`);
assert.equal(slots.release(123456), -1, "a face without a slot");
const small = new FaceSlots(2);
assert.equal(small.take(0), 0);
assert.equal(small.take(1), 1);
assert.equal(small.take(2), -1, "full");

assert.deepEqual(slotRanges([]), []);
assert.deepEqual(slotRanges([5, 3, 4, 4]), [[3, 6]]);
assert.deepEqual(slotRanges([0, 10, 100], 32), [[0, 11], [100, 101]]);
assert.deepEqual(slotRanges([0, 100], 200), [[0, 101]]);
console.log("face-slots.test: ok");
