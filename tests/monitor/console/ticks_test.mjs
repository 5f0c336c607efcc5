// The console's axis numbers (services/monitor/console/src/ticks.js), in node:
//   node --test ticks_test.mjs
import { test } from "node:test";
import assert from "node:assert/strict";
import {
  MAX_TICKS,
  MIN_REL_SPAN,
  decimalsFor,
  paddedRange,
  tickLabels,
  tickSplits,
} from "../../../services/monitor/console/src/ticks.js";

test("ticks are the multiples of the increment in the range", () => {
  assert.deepEqual(tickSplits(-0.25, 1.1, 0.5), [0, 0.5, 1]);
  assert.deepEqual(tickSplits(0, 2, 1), [0, 1, 2]); // both ends, on a tick, are in
  assert.deepEqual(tickSplits(1500, 1500.75, 0.25), [1500, 1500.25, 1500.5, 1500.75]);
  const s = tickSplits(0.1, 0.7, 0.1); // 3 * 0.1 = 0.30000000000000004: still 7 ticks
  assert.equal(s.length, 7);
  assert.ok(Math.abs(s[6] - 0.7) < 1e-12);
  assert.ok(!Object.is(tickSplits(-1, 1, 1)[1], -0));
});

test("an increment below the values' resolution ends the ticks (uPlot's loop never ended)", () => {
  // what the console met: a near-constant series, its range a few units in the last place
  const v = 53.13010235415598;
  const ulp = 7.105427357601002e-15;
  const s = tickSplits(v, v + 8 * ulp, 1e-15);
  assert.ok(s.length >= 1 && s.length <= 9, `${s.length} ticks`);
  for (let i = 1; i < s.length; i++) assert.ok(s[i] > s[i - 1]);
  const t = tickSplits(1737.4e3, 1737.4e3 + 1e-9, 1e-13); // ulp 2.3e-10 there
  assert.ok(t.length >= 1 && t.length <= 6, `${t.length} ticks`);
});

test("never more than MAX_TICKS, and nothing for a bad range", () => {
  assert.equal(tickSplits(0, 1e6, 1).length, MAX_TICKS);
  assert.deepEqual(tickSplits(1, 0, 0.1), []);
  assert.deepEqual(tickSplits(0, 1, 0), []);
  assert.deepEqual(tickSplits(0, 1, -1), []);
  assert.deepEqual(tickSplits(NaN, 1, 0.1), []);
  assert.deepEqual(tickSplits(0, Infinity, 0.1), []);
  assert.deepEqual(tickSplits(0, 1, NaN), []);
});

test("a range is padded, and never narrower than its values can resolve", () => {
  assert.deepEqual(paddedRange(0, 100, 0.02), [-2, 102]);
  assert.deepEqual(paddedRange(100, 0, 0.02), [-2, 102]);
  assert.deepEqual(paddedRange(3, 3), [2.5, 3.5]);
  assert.equal(paddedRange(NaN, 1), null);
  assert.equal(paddedRange(0, Infinity), null);
  const v = 53.13010235415598;
  const [a, b] = paddedRange(v, v + 7.105427357601002e-15, 0.02);
  assert.ok(b - a >= v * MIN_REL_SPAN * 0.999, `span ${b - a}`);
  assert.ok(a < v && b > v);
  // ticks in that range at a tenth of its span are distinct numbers
  const incr = (b - a) / 10;
  const s = tickSplits(a, b, incr);
  assert.ok(s.length >= 9, `${s.length} ticks`);
});

test("labels take the decimals their increment needs, distinct for distinct ticks", () => {
  assert.equal(decimalsFor(0.25), 2);
  assert.equal(decimalsFor(2.5), 1);
  assert.equal(decimalsFor(500), 0);
  assert.deepEqual(tickLabels([99.9, 100, 100.1], 0.1), ["99.9", "100.0", "100.1"]);
  assert.deepEqual(tickLabels([1500, 1500.25], 0.25), ["1,500.00", "1,500.25"]);
  assert.deepEqual(tickLabels([-1e-17, 0.5], 0.5), ["0.0", "0.5"]); // no -0.0
  const fine = tickLabels([0, 1e-7, 2e-7], 1e-7);
  assert.equal(new Set(fine).size, 3, fine.join(" "));
  const near = tickLabels([53.1301016, 53.1301017], 1e-7);
  assert.notEqual(near[0], near[1]);
});
