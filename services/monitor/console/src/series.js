// Decimated columns for the plots: at most one row per `interval` seconds of sim time, and at most
// `cap` rows (past it every other row is dropped and the interval doubles, so the whole run stays
// in view at an even density).

export class Series {
  /**
   * @param {number} ncols number of columns (uPlot's data: column 0 is x)
   * @param {{interval?: number, cap?: number}} opts
   */
  constructor(ncols, { interval = 0.25, cap = 20000 } = {}) {
    this.cols = Array.from({ length: ncols }, () => []);
    this.interval = interval;
    this.cap = cap;
    this.next = -Infinity; // sim time [s] of the next row accepted
    this.stamp = 0; // bumped on every change (a consumer redraws when it differs from what it drew)
    this.version = 0; // bumped when rows are dropped (consumers that append must rebuild)
    this.xmin = Infinity;
    this.xmax = -Infinity;
  }

  get length() {
    return this.cols[0].length;
  }

  /** Whether a sample at sim time t [s] would be kept. */
  due(t) {
    return t >= this.next;
  }

  /** Append a row taken at sim time t [s]. */
  push(t, row) {
    for (let i = 0; i < this.cols.length; i++) {
      const v = row[i];
      this.cols[i].push(typeof v === "number" && Number.isFinite(v) ? v : null);
    }
    const x = row[0];
    if (Number.isFinite(x)) {
      if (x < this.xmin) this.xmin = x;
      if (x > this.xmax) this.xmax = x;
    }
    this.next = t + this.interval;
    this.stamp++;
    if (this.length > this.cap) this.thin();
  }

  thin() {
    for (let i = 0; i < this.cols.length; i++) {
      const c = this.cols[i];
      const out = [];
      for (let k = 0; k < c.length; k += 2) out.push(c[k]);
      // keep the newest row
      if ((c.length - 1) % 2 !== 0) out.push(c[c.length - 1]);
      this.cols[i] = out;
    }
    this.interval *= 2;
    this.version++;
  }
}
