// Axis numbers of the plots: tick positions, ranges and labels. Pure (no DOM, no uPlot), so node
// tests it (tests/monitor/console/ticks_test.mjs).

export const MAX_DEC = 6; // decimals for an increment of 1e-6 or more (finer: see tickLabels)
export const MAX_TICKS = 200; // more ticks than any axis has room for
// The narrowest span of a range, relative to the size of its values: about 1e7 times a double's
// resolution, so ticks a tenth of it apart are distinct numbers.
export const MIN_REL_SPAN = 1e-9;

const numFormats = new Map();

/** en-US format with exactly dec decimals and thousands separators ("1,500.25"). */
export function fixed(v, dec) {
  let f = numFormats.get(dec);
  if (!f) {
    f = new Intl.NumberFormat("en-US", { minimumFractionDigits: dec, maximumFractionDigits: dec });
    numFormats.set(dec, f);
  }
  return f.format(v);
}

/** Decimals that show every multiple of incr exactly: 0.25 -> 2, 0.5 -> 1, 2.5 -> 1, 500 -> 0. */
export function decimalsFor(incr, max = 15) {
  if (!(incr > 0) || !Number.isFinite(incr)) return 0;
  let d = Math.max(0, -Math.floor(Math.log10(incr) + 1e-9));
  for (; d < max; d++) {
    const m = incr * 10 ** d;
    if (Math.abs(m - Math.round(m)) <= 1e-6 * m) break;
  }
  return Math.min(d, max);
}

/**
 * Tick positions: the multiples of incr in [min, max], each computed from its index, increasing,
 * at most MAX_TICKS. (uPlot's own adds incr to the previous tick and rounds: with an increment
 * under the values' resolution, 53.13010235415598 + 1e-15 rounds back to itself and the loop
 * never ends, until the array outgrows what V8 allows: "Invalid array length".)
 */
export function tickSplits(min, max, incr) {
  if (!Number.isFinite(min) || !Number.isFinite(max) || !Number.isFinite(incr) || !(incr > 0) || max < min) {
    return [];
  }
  const out = [];
  const slack = incr * 1e-9; // a tick on the boundary, off by float noise, is still in
  for (let k = Math.ceil(min / incr - 1e-9); out.length < MAX_TICKS; k++) {
    const v = k * incr;
    if (v > max + slack) break;
    if (out.length > 0 && v <= out[out.length - 1]) break; // incr below the resolution of v
    out.push(v === 0 ? 0 : v); // no -0
  }
  return out;
}

/**
 * A range for values from a to b: padded by pad × its span on each side, and no narrower than
 * MIN_REL_SPAN of the values' size (a near-constant series gets a range its ticks can resolve);
 * one value (a === b) gets ±0.5.
 */
export function paddedRange(a, b, pad = 0.02) {
  if (!Number.isFinite(a) || !Number.isFinite(b)) return null;
  if (b < a) [a, b] = [b, a];
  const mag = Math.max(Math.abs(a), Math.abs(b));
  const minSpan = Math.max(mag * MIN_REL_SPAN, Number.MIN_VALUE);
  if (a === b) return [a - 0.5, b + 0.5];
  if (b - a < minSpan) {
    const mid = a / 2 + b / 2;
    return [mid - minSpan / 2, mid + minSpan / 2];
  }
  const p = (b - a) * pad;
  return [a - p, b + p];
}

/** Labels for ticks at a spacing of incr, distinct for distinct ticks. */
export function tickLabels(splits, incr) {
  let maxAbs = 0;
  for (const v of splits) if (v != null && Number.isFinite(v)) maxAbs = Math.max(maxAbs, Math.abs(v));
  const dec = decimalsFor(incr);
  const zero = Number.isFinite(incr) && incr > 0 ? incr * 1e-6 : 0;
  const clean = (v) => (Math.abs(v) <= zero ? 0 : v); // no "-0.00" from float noise
  let label;
  if (dec <= MAX_DEC) {
    label = (v) => fixed(clean(v), dec);
  } else {
    // increment below 1e-6 (a near-constant series, a deep zoom): the shorter of fixed point with
    // all the decimals needed ("53.1301016") and x.xxe-N with the mantissa digits needed ("3e-7")
    const e = maxAbs > 0 ? Math.floor(Math.log10(maxAbs)) : 0;
    const p = Math.min(12, decimalsFor(incr / 10 ** e));
    const intDigits = Math.max(1, e + 1);
    if (intDigits + dec <= p + 5) label = (v) => fixed(clean(v), dec);
    else label = (v) => (clean(v) === 0 ? "0" : v.toExponential(p));
  }
  return splits.map((v) => (v == null || !Number.isFinite(v) ? "" : label(v)));
}
