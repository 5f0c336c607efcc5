// The console's derived quantities that are not drawing: the reference trajectory in the plot's
// coordinates, the altitude plot's columns with it, and the stream's latency statistics. Pure
// (no DOM), run by node's test runner (tests/monitor/console/overlay_test.mjs).

import { angleBetween, cross, dot, norm } from "./vec.js";

/**
 * The reference's points as the altitude plot draws the truth: downrange [km] as the angle from
 * r0 (the first truth position the page saw) times R, altitude [km] above the sphere. With n0
 * (r0 x v0, the flight's plane when the page started), a point behind r0 (a page opened after
 * BRAKING entry) has a negative downrange instead of folding over onto the path ahead.
 * @param {{r_I_m: number[][]}} ref the monitor's ReferenceTrajectory message (ok)
 * @param {number[]} r0 MCI [m]
 * @param {number} R lunar radius [m]
 * @param {number[] | null} [n0] normal of the flight's plane at r0 (any length)
 * @returns {{x: number[], y: number[]}}
 */
export function referenceInPlot(ref, r0, R, n0 = null) {
  const x = [];
  const y = [];
  for (const r of ref.r_I_m ?? []) {
    if (!Array.isArray(r) || r.length !== 3 || !r.every(Number.isFinite)) continue;
    const behind = n0 != null && dot(cross(r0, r), n0) < 0;
    x.push(((behind ? -1 : 1) * R * angleBetween(r0, r)) / 1000);
    y.push((norm(r) - R) / 1000);
  }
  return { x, y };
}

/**
 * uPlot columns for the truth (in time order) followed by the reference: one x column, the truth's
 * y with nulls under the reference's rows and the reference's y with nulls under the truth's, so
 * each line is drawn on its own points in its own order.
 */
export function withOverlay(tx, ty, rx, ry) {
  const n = tx.length;
  const m = rx.length;
  const x = new Array(n + m);
  const a = new Array(n + m);
  const b = new Array(n + m);
  for (let i = 0; i < n; i++) {
    x[i] = tx[i];
    a[i] = ty[i];
    b[i] = null;
  }
  for (let j = 0; j < m; j++) {
    x[n + j] = rx[j];
    a[n + j] = null;
    b[n + j] = ry[j];
  }
  return [x, a, b];
}

/** The smallest and largest finite value of some arrays ([Infinity, -Infinity] when none). */
export function extent(...arrays) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const arr of arrays) {
    for (const v of arr) {
      if (Number.isFinite(v)) {
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
  }
  return [lo, hi];
}

/** The q-quantile (0..1) of sorted values, nearest rank; NaN when there are none. */
export function quantile(sorted, q) {
  if (sorted.length === 0) return NaN;
  const k = Math.min(sorted.length - 1, Math.max(0, Math.ceil(q * sorted.length) - 1));
  return sorted[k];
}

/** The last `cap` values of a stream of samples, with their quantiles. */
export class Window {
  constructor(cap = 2000) {
    this.cap = cap;
    this.values = [];
    this.next = 0;
    this.count = 0; // every value seen
  }

  add(v) {
    if (!Number.isFinite(v)) return;
    this.count++;
    if (this.values.length < this.cap) this.values.push(v);
    else {
      this.values[this.next] = v;
      this.next = (this.next + 1) % this.cap;
    }
  }

  /** {n, p50, p99, max} of the window. */
  summary() {
    const s = [...this.values].sort((p, q) => p - q);
    return { n: s.length, p50: quantile(s, 0.5), p99: quantile(s, 0.99), max: s.length ? s[s.length - 1] : NaN };
  }
}
