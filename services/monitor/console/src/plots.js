// uPlot charts in the dark theme, sized to their container, redrawn by the caller's tick.

import uPlot from "uplot";

const AXIS = "#9aa4b8";
const GRID = "#262c38";
const FONT = "11px system-ui, sans-serif";
const LABEL_FONT = "bold 11px system-ui, sans-serif";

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

function fmt(digits) {
  return (u, v) => (v == null || !Number.isFinite(v) ? "–" : v.toFixed(digits));
}

function axis(label, { scale, side, grid = true } = {}) {
  const a = {
    label,
    stroke: AXIS,
    font: FONT,
    labelFont: LABEL_FONT,
    labelSize: 16,
    size: 46,
    gap: 3,
    ticks: { stroke: GRID, width: 1, size: 4 },
    grid: { show: grid, stroke: GRID, width: 1 },
  };
  if (scale) a.scale = scale;
  if (side != null) a.side = side;
  return a;
}

/**
 * A live chart.
 * @param {HTMLElement} el container (its size is followed)
 * @param {object} o
 * @param {string} o.xLabel  x axis label with unit
 * @param {{label: string, scale?: string, digits?: number, color?: string}[]} o.series y series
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
        if (!r || !Number.isFinite(r[0]) || !Number.isFinite(r[1])) return [min ?? 0, max ?? 1];
        let [a, b] = r;
        if (a === b) {
          a -= 0.5;
          b += 0.5;
        }
        const pad = (b - a) * 0.02;
        return [a - pad, b + pad];
      };
    }
    const axes = [axis(xLabel)];
    let first = true;
    for (const [name, s] of Object.entries(scales)) {
      scaleOpts[name] = { auto: !s.range };
      if (s.range) scaleOpts[name].range = s.range;
      axes.push(axis(s.label, { scale: name, side: first ? 3 : 1, grid: first }));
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
        { label: xLabel, value: fmt(xDigits) },
        ...series.map((s, i) => ({
          label: s.label,
          scale: s.scale ?? Object.keys(scales)[0],
          stroke: s.color ?? COLORS[i % COLORS.length],
          width: 1.5,
          points: { show: false },
          spanGaps: false,
          value: fmt(s.digits ?? 2),
        })),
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
