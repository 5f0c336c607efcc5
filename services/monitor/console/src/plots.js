// uPlot charts in the dark theme, sized to their container, redrawn by the caller's tick.

import uPlot from "uplot";
import { MAX_DEC, decimalsFor, fixed, paddedRange, tickLabels, tickSplits } from "./ticks.js";

const AXIS = "#9aa4b8";
const GRID = "#262c38";
const FONT = "11px system-ui, sans-serif";
const LABEL_FONT = "bold 11px system-ui, sans-serif";
const AXIS_SIZE = 46;

export const COLORS = ["#4fc3f7", "#ffb74d", "#81c784", "#e57373", "#ba68c8", "#fff176"];

/**
 * Run fn with 2-D canvas contexts created CPU-rasterized (willReadFrequently). uPlot takes its
 * context once, at construction. A GPU-accelerated canvas makes the main thread wait for the GPU
 * after each redraw (backpressure); with a slow or software GPU (SwiftShader, headless) that wait
 * delayed the stream's messages by seconds. Drawing a few thousand line points on the CPU is cheap.
 */
function withCpuCanvas(fn) {
  const proto = HTMLCanvasElement.prototype;
  const orig = proto.getContext;
  proto.getContext = function (type, attrs) {
    if (type === "2d") return orig.call(this, type, { ...(attrs || {}), willReadFrequently: true });
    return orig.call(this, type, attrs);
  };
  try {
    return fn();
  } finally {
    proto.getContext = orig;
  }
}

// Number labels. uPlot's default (Intl, at most 3 decimals) prints the same label for distinct
// ticks of a small range ("100 100 100" for 99.9..100.1 km, "0 0 0" for a few mm): the tick labels
// here take as many decimals as the tick increment needs (ticks.js), the legend one more.

/** Axis option `values`: labels that fit the tick increment uPlot found (foundIncr). */
function axisValues(incrs, scale) {
  return (u, splits, axisIdx, foundSpace, foundIncr) => {
    incrs[scale] = foundIncr;
    return tickLabels(splits, foundIncr);
  };
}

/**
 * Series option `value` (the legend): the value at the cursor with one decimal more than the
 * ticks of its axis (at least minDigits), "–" when there is none.
 */
function legendValue(incrs, scale, minDigits) {
  return (u, v, seriesIdx, idx) => {
    if (idx == null || v == null || !Number.isFinite(v)) return "–";
    const incr = incrs[scale];
    if (!(incr > 0)) return fixed(v, minDigits);
    const tickDec = decimalsFor(incr);
    if (tickDec > MAX_DEC && Math.abs(v) < 1) return tickLabels([v], incr / 10)[0]; // x.xxxe-N
    const dec = Math.max(minDigits, Math.min(MAX_DEC, tickDec + 1));
    return fixed(Math.abs(v) < 0.5 * 10 ** -dec ? 0 : v, dec);
  };
}

let measureCtx = null;
function textWidth(text) {
  if (!measureCtx) {
    measureCtx = document.createElement("canvas").getContext("2d");
    measureCtx.font = FONT;
  }
  return measureCtx.measureText(text).width;
}

/** Axis option `size` of a vertical axis: wide enough for its longest tick label. */
function verticalAxisSize(u, values, axisIdx, cycleNum) {
  const a = u.axes[axisIdx];
  if (cycleNum > 1 && a._size) return a._size; // settle: no back and forth between two widths
  let w = 0;
  for (const v of values ?? []) if (v) w = Math.max(w, textWidth(v));
  return Math.max(AXIS_SIZE, Math.ceil(a.ticks.size + a.gap + w + 4));
}

/** Axis option `space` of a horizontal axis: tick spacing that leaves room for its labels. */
function horizontalAxisSpace(u, axisIdx, min, max, dim) {
  if (!Number.isFinite(min) || !Number.isFinite(max) || !(dim > 0)) return 50;
  const incr = ((max - min) * 50) / dim; // roughly the increment at the default spacing
  if (!(incr > 0)) return 50;
  const dec = Math.min(MAX_DEC, Math.max(0, -Math.floor(Math.log10(incr))) + 1); // + 1: 0.25, 2.5
  const widest = Math.max(textWidth(fixed(min, dec)), textWidth(fixed(max, dec)));
  return Math.max(50, Math.ceil(widest + 14));
}

function axis(label, incrs, { scale = "x", side, grid = true } = {}) {
  const vertical = side === 1 || side === 3;
  const a = {
    label,
    stroke: AXIS,
    font: FONT,
    labelFont: LABEL_FONT,
    labelSize: 16,
    size: vertical ? verticalAxisSize : AXIS_SIZE,
    gap: 3,
    ticks: { stroke: GRID, width: 1, size: 4 },
    grid: { show: grid, stroke: GRID, width: 1 },
    values: axisValues(incrs, scale),
    // uPlot's own never ends for a scale of one value (90..90 in the pitch plot): ticks.js
    splits: (u, axisIdx, min, max, incr) => tickSplits(min, max, incr),
  };
  if (!vertical) a.space = horizontalAxisSpace;
  if (scale !== "x") a.scale = scale;
  if (side != null) a.side = side;
  return a;
}

/**
 * A live chart.
 * @param {HTMLElement} el container (its size is followed)
 * @param {object} o
 * @param {string} o.xLabel  x axis label with unit
 * @param {{label: string, scale?: string, digits?: number, color?: string, dash?: number[], spanGaps?: boolean}[]} o.series
 *   y series (dash: a dashed line; spanGaps: drawn across the rows where it has no value)
 * @param {{[scale: string]: {label: string, range?: [number, number], side?: number}}} o.scales y scales
 * @param {(() => [number, number]) | null} [o.xRange] x range (for an x that is not sorted)
 * @param {number} [o.xDigits]
 */
export class LivePlot {
  constructor(el, { xLabel, series, scales, xRange = null, xDigits = 1 }) {
    this.el = el;
    this.zoomed = false;
    this.points = 0;
    const scaleOpts = { x: { time: false } };
    if (xRange) {
      scaleOpts.x.range = (u, min, max) => {
        const r = xRange();
        return (r && paddedRange(r[0], r[1], 0.02)) || [min ?? 0, max ?? 1];
      };
    }
    const incrs = {}; // scale -> tick increment of its axis, as last drawn (for the legend)
    const axes = [axis(xLabel, incrs)];
    let first = true;
    for (const [name, s] of Object.entries(scales)) {
      scaleOpts[name] = { auto: !s.range };
      if (s.range) scaleOpts[name].range = s.range;
      axes.push(axis(s.label, incrs, { scale: name, side: first ? 3 : 1, grid: first }));
      first = false;
    }
    const opts = {
      width: Math.max(100, el.clientWidth),
      height: Math.max(80, el.clientHeight - 24),
      pxAlign: false,
      scales: scaleOpts,
      axes,
      legend: { show: true, live: true },
      cursor: { drag: { x: true, y: false }, points: { size: 5 } },
      series: [
        { label: xLabel, value: legendValue(incrs, "x", xDigits) },
        ...series.map((s, i) => {
          const scale = s.scale ?? Object.keys(scales)[0];
          return {
            label: s.label,
            scale,
            stroke: s.color ?? COLORS[i % COLORS.length],
            width: 1.5,
            points: { show: false },
            spanGaps: s.spanGaps ?? false,
            ...(s.dash ? { dash: s.dash } : {}),
            value: legendValue(incrs, scale, s.digits ?? 2),
          };
        }),
      ],
      hooks: {
        setSelect: [
          (u) => {
            if (u.select.width > 0) this.zoomed = true;
          },
        ],
      },
    };
    this.data = [[], ...series.map(() => [])];
    this.u = withCpuCanvas(() => new uPlot(opts, this.data, el));
    // double click resets the zoom (uPlot's own handler), and live rescaling resumes
    this.u.over.addEventListener("dblclick", () => {
      this.zoomed = false;
      this.u.setData(this.data, true);
    });
    this.resize = () => {
      const legend = this.u.root.querySelector(".u-legend");
      const lh = legend ? legend.offsetHeight : 0;
      const w = Math.max(100, Math.floor(el.clientWidth));
      const h = Math.max(60, Math.floor(el.clientHeight - lh - 4));
      if (w !== this.u.width || h !== this.u.height) this.u.setSize({ width: w, height: h });
    };
    new ResizeObserver(() => this.resize()).observe(el);
    requestAnimationFrame(this.resize);
  }

  /** Show columns (uPlot's data layout); keeps a zoom the user made. */
  setData(cols) {
    this.data = cols;
    this.points = cols[0].length;
    if (this.zoomed) {
      this.u.setData(cols, false);
      this.u.redraw(); // same x range, paths rebuilt, y rescaled to what is in view
    } else {
      this.u.setData(cols, true);
    }
  }
}
