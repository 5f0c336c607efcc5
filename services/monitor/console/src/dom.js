// DOM helpers. Everything from the stream is shown through textContent: no HTML is ever built
// from data.

export const $ = (sel) => document.querySelector(sel);

/** Create an element with a class and text (text via textContent). */
export function el(tag, cls, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text != null) e.textContent = String(text);
  return e;
}

/** Set an element's text only when it changed (cheap to call every tick). */
export function setText(node, text) {
  const s = String(text);
  if (node.textContent !== s) node.textContent = s;
}

export function setClass(node, cls) {
  if (node.className !== cls) node.className = cls;
}

/** Number as text: fixed digits, "–" when not finite. BigInt printed as is. */
export function num(v, digits = 1) {
  if (typeof v === "bigint") return v.toString();
  if (v == null || !Number.isFinite(v)) return "–";
  return v.toFixed(digits);
}

/**
 * A two-column key/value table whose rows are kept by key and updated in place.
 */
export class KvTable {
  constructor(table) {
    this.table = table;
    this.rows = new Map();
  }

  /** @param {[string, string, string?][]} entries key, value, optional class of the value */
  set(entries) {
    for (const [k, v, cls] of entries) {
      let row = this.rows.get(k);
      if (!row) {
        const tr = el("tr");
        const th = el("th", null, k);
        const td = el("td");
        tr.append(th, td);
        this.table.append(tr);
        row = { tr, td };
        this.rows.set(k, row);
      }
      setText(row.td, v);
      setClass(row.td, cls || "");
    }
  }
}

/** The messages log: bounded, newest at the bottom, follows the end unless scrolled up. */
export class MessageLog {
  constructor(node, max = 600) {
    this.node = node;
    this.max = max;
  }

  /**
   * @param {string} text
   * @param {"info"|"warn"|"error"|"ok"|"phase"|"cmd"} kind
   * @param {number|null} simTimeS sim time of the event [s] when known
   */
  add(text, kind = "info", simTimeS = null) {
    const n = this.node;
    const atEnd = n.scrollHeight - n.scrollTop - n.clientHeight < 24;
    const row = el("div", `log-row log-${kind}`);
    const wall = new Date();
    const hh = String(wall.getHours()).padStart(2, "0");
    const mm = String(wall.getMinutes()).padStart(2, "0");
    const ss = String(wall.getSeconds()).padStart(2, "0");
    row.append(
      el("span", "log-wall", `${hh}:${mm}:${ss}`),
      el("span", "log-sim", simTimeS == null || !Number.isFinite(simTimeS) ? "" : `t=${simTimeS.toFixed(1)}s`),
      el("span", "log-text", text),
    );
    n.append(row);
    while (n.childElementCount > this.max) n.firstElementChild.remove();
    if (atEnd) n.scrollTop = n.scrollHeight;
  }

  clear() {
    this.node.replaceChildren();
  }
}
