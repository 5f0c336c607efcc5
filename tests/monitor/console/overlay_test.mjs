// The console's reference overlay and latency statistics (services/monitor/console/src/overlay.js):
//   node --test overlay_test.mjs
import { test } from "node:test";
import assert from "node:assert/strict";
import { Window, extent, quantile, referenceInPlot, withOverlay } from "../../../services/monitor/console/src/overlay.js";

const R = 1737400;

test("the reference is placed in the plot as the truth is: arc from r0, height above the sphere", () => {
  const r0 = [R + 15000, 0, 0];
  const th = 100000 / R; // 100 km along the surface
  const ref = {
    r_I_m: [
      [R + 15000, 0, 0],
      [(R + 5000) * Math.cos(th), (R + 5000) * Math.sin(th), 0],
      [1, 2], // not a point: skipped
      [NaN, 0, 0],
    ],
  };
  const { x, y } = referenceInPlot(ref, r0, R);
  assert.equal(x.length, 2);
  assert.ok(Math.abs(x[0]) < 1e-9);
  assert.ok(Math.abs(y[0] - 15) < 1e-9);
  assert.ok(Math.abs(x[1] - 100) < 1e-6);
  assert.ok(Math.abs(y[1] - 5) < 1e-6);
  assert.deepEqual(referenceInPlot({}, r0, R), { x: [], y: [] });
  // a page opened after BRAKING entry: the reference's start lies behind r0 (flying +y here)
  const behind = { r_I_m: [[(R + 20000) * Math.cos(-th), (R + 20000) * Math.sin(-th), 0], r0] };
  const n0 = [0, 0, 1]; // r0 x v0 with v0 along +y
  const b = referenceInPlot(behind, r0, R, n0);
  assert.ok(Math.abs(b.x[0] + 100) < 1e-6, String(b.x[0])); // -100 km, not +100
  assert.ok(Math.abs(referenceInPlot(behind, r0, R).x[0] - 100) < 1e-6); // without the plane: unsigned
});

test("the overlay's columns keep each line on its own rows, in its own order", () => {
  const [x, a, b] = withOverlay([0, 2, 1], [10, 9, 8], [0, 5], [10, 0]);
  assert.deepEqual(x, [0, 2, 1, 0, 5]);
  assert.deepEqual(a, [10, 9, 8, null, null]);
  assert.deepEqual(b, [null, null, null, 10, 0]);
  assert.deepEqual(withOverlay([1], [2], [], []), [[1], [2], [null]]);
  assert.deepEqual(extent([3, NaN, -1], [7, null]), [-1, 7]);
  assert.deepEqual(extent([]), [Infinity, -Infinity]);
});

test("latency quantiles are nearest-rank over the newest values", () => {
  assert.ok(Number.isNaN(quantile([], 0.5)));
  assert.equal(quantile([1, 2, 3, 4], 0.5), 2);
  assert.equal(quantile([1, 2, 3, 4], 0.99), 4);
  const w = new Window(100);
  for (let i = 1; i <= 1000; i++) w.add(i);
  w.add(NaN); // not a latency: not counted
  const s = w.summary();
  assert.equal(w.count, 1000);
  assert.equal(s.n, 100); // only the newest 100: 901..1000
  assert.equal(s.p50, 950);
  assert.equal(s.p99, 999);
  assert.equal(s.max, 1000);
});
