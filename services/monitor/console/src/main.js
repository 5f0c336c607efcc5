// lunar console: a browser client of lunar-monitor's live stream (Foxglove WebSocket protocol,
// foxglove.websocket.v1). It decodes the CDR samples with the IDL the server advertises, plots the
// descent, shows the bench's health, and sends operator commands on lunar/BenchControl (JSON).
//
// Performance: the stream may run at ~10x real time (TruthState ~2000 msg/s). A message handler
// only counts and files the sample; the high-rate topics are decoded only when a plot takes a row
// (one per 0.25 s of sim time) or when the UI tick (5 Hz) shows the newest one. The plots and the
// 3-D view are redrawn by that tick only.
//
// Security: everything from the stream is shown through textContent, uPlot or three.js.

import { FoxgloveClient } from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

import { $, el, setText, setClass, num, KvTable, MessageLog } from "./dom.js";
import { Series } from "./series.js";
import { LivePlot } from "./plots.js";
import { Window, extent, referenceInPlot, withOverlay } from "./overlay.js";
import { View3D } from "./view3d.js";
import { DEG, angleBetween, cross, dot, norm, relativeVelocity, rotate, sub as vsub, surfacePoint } from "./vec.js";

// ---------------------------------------------------------------------------------------------
// Constants

const TICK_MS = 200; // UI tick: at most 5 redraws a second
const DECIMATE_S = 0.25; // one plotted row per series per 0.25 s of sim time
const CAP = 20000; // at most this many rows per series
const HEARTBEAT_STALE_S = 2; // the monitor's own liveness timeout

// lunar/SimClock is not subscribed: it comes at the bus rate (as often as TruthState) and the Time
// frames carry the same sim time; the run state shown is inferred from the data.
const TOPICS = {
  truth: "lunar/TruthState",
  thrust: "lunar/ThrustCommand",
  nav: "lunar/NavState",
  guidance: "lunar/GuidanceStatus",
  touchdown: "lunar/TouchdownReport",
  bench: "lunar/BenchControl",
  heartbeat: "lunar/Heartbeat",
  can: "lunar/CanBridgeStats",
  // the monitor's own, in JSON
  reference: "lunar/monitor/ReferenceTrajectory",
  probe: "lunar/monitor/StreamProbe",
};

// Names when the schema does not give them (the schema's enums are used when it does).
const FALLBACK_ENUMS = {
  "lunar::msg::GuidancePhase": ["COAST", "IGNITION_WAIT", "BRAKING", "TERMINAL", "TOUCHDOWN", "ABORT", "FAULT"],
  "lunar::msg::ProcessState": ["STARTING", "READY", "RUNNING", "STOPPING", "FAILED"],
  "lunar::msg::TouchdownOutcome": ["CONTACT", "TIME_LIMIT", "PROPELLANT_EXHAUSTED"],
  "lunar::msg::RunState": ["WAITING", "RUNNING", "FINISHED"],
  "lunar::msg::BenchCommand": ["START", "STOP", "ARM", "DESCEND", "ABORT", "RETARGET"],
  "lunar::msg::ThrustMode": ["THROTTLE", "NEWTONS"],
};
const BOARD_STATES = ["BOOTING", "WAITING_HANDOVER", "READY", "RUNNING", "SAFE_MODE", "CONFIG_ERROR"];
const BUS_STATES = ["ERROR_ACTIVE", "ERROR_WARNING", "ERROR_PASSIVE", "BUS_OFF", "DOWN"];

const STATUS_KIND = { 0: "info", 1: "warn", 2: "error" };

// ---------------------------------------------------------------------------------------------
// State exposed for tests

const pub = {
  counts: {},
  points: {
    "plot-alt-downrange": 0,
    "plot-speed": 0,
    "plot-pitch": 0,
    "plot-throttle": 0,
    "plot-nav-error": 0,
    "view-3d": 0,
  },
  phase: "",
  redraws: 0,
  connection: "connecting",
  decodeErrors: {},
  // the reference trajectory drawn: {reason, ok, error, points}
  reference: null,
  // the stream's latency from the plant's writing of a TruthState to this page [ms]: {n, p50,
  // p99, max}, and its parts: to the monitor's receipt (DDS), and the monitor's own share
  latency: null,
  latencyParts: null,
  probesUnmatched: 0,
};
window.lunarConsole = pub;

// ---------------------------------------------------------------------------------------------
// Page

const ui = {
  connection: $("#connection"),
  runInfo: $("#run-info"),
  runState: $("#run-state"),
  simTime: $("#sim-time"),
  phase: $("#phase"),
  guidanceMessage: $("#guidance-message"),
  token: $("#token"),
  btnArm: $("#btn-arm"),
  btnDescend: $("#btn-descend"),
  btnAbort: $("#btn-abort"),
  btnRetarget: $("#btn-retarget"),
  siteLat: $("#site-lat"),
  siteLon: $("#site-lon"),
  commandName: $("#command-name"),
  commandStatus: $("#command-status"),
  confirm: $("#confirm-abort"),
  confirmYes: $("#confirm-abort-yes"),
  confirmNo: $("#confirm-abort-no"),
  messages: $("#messages"),
  verdict: $("#verdict"),
  limits: $("#limits"),
  healthRows: $("#health-rows"),
  latency: $("#stream-latency"),
  can: $("#can-stats"),
  navPairs: $("#nav-pairs"),
  guidance: $("#guidance"),
  viewExag: $("#view-exag"),
  viewFollow: $("#view-follow"),
  viewFit: $("#view-fit"),
  logClear: $("#log-clear"),
};

const log = new MessageLog(ui.messages);
const guidanceTable = new KvTable(ui.guidance);

// ---------------------------------------------------------------------------------------------
// Run facts (serverInfo metadata)

const run = {
  meta: {},
  R: 1737400, // [m], replaced by moon_radius_m
  omega: 0, // [rad/s] about z
  siteLat: NaN,
  siteLon: NaN,
  limits: { vertical: NaN, horizontal: NaN, tilt: NaN, miss: NaN },
  crash: { vertical: NaN, horizontal: NaN, tilt: NaN },
};

function metaNumber(key) {
  const v = run.meta[key];
  if (typeof v !== "string" || v.trim() === "") return NaN;
  const x = Number(v);
  return Number.isFinite(x) ? x : NaN;
}

function applyMetadata(meta) {
  run.meta = meta && typeof meta === "object" ? meta : {};
  const R = metaNumber("moon_radius_m");
  if (Number.isFinite(R) && R > 0) run.R = R;
  else log.add("serverInfo metadata has no moon_radius_m: using 1737.4 km", "warn");
  const w = metaNumber("moon_rotation_radps");
  run.omega = Number.isFinite(w) ? w : 0;
  run.siteLat = metaNumber("site_lat_deg");
  run.siteLon = metaNumber("site_lon_deg");
  run.limits = {
    vertical: metaNumber("limit_vertical_speed_mps"),
    horizontal: metaNumber("limit_horizontal_speed_mps"),
    tilt: metaNumber("limit_tilt_deg"),
    miss: metaNumber("limit_miss_distance_m"),
  };
  run.crash = {
    vertical: metaNumber("crash_vertical_speed_mps"),
    horizontal: metaNumber("crash_horizontal_speed_mps"),
    tilt: metaNumber("crash_tilt_deg"),
  };
  const m = run.meta;
  const parts = [m.scenario ?? "?", `run ${m.run_id ?? "?"}`, m.mode ?? "?", m.lunar_version ? `v${m.lunar_version}` : ""];
  setText(ui.runInfo, parts.filter(Boolean).join(" · "));
  ui.runInfo.title = Object.entries(m)
    .map(([k, v]) => `${k} = ${v}`)
    .join("\n");
  if (Number.isFinite(run.siteLat) && ui.siteLat.value === "") ui.siteLat.value = String(run.siteLat);
  if (Number.isFinite(run.siteLon) && ui.siteLon.value === "") ui.siteLon.value = String(run.siteLon);
  view.setRadius(run.R);
}

// ---------------------------------------------------------------------------------------------
// Series and plots

// truth: 0 downrange [km], 1 altitude [km], 2 t [s], 3 speed, 4 vertical speed (down +), 5 horizontal
// speed [m/s], 6..8 local vertical (unit), 9 altitude [km] (for the 3-D path)
const truthSeries = new Series(10, { interval: DECIMATE_S, cap: CAP });
const pitchSeries = new Series(2, { interval: DECIMATE_S, cap: CAP }); // t, alpha [deg]
const thrustSeries = new Series(3, { interval: DECIMATE_S, cap: CAP }); // t, throttle, direction [deg]
const navSeries = new Series(3, { interval: DECIMATE_S, cap: CAP }); // t, |dr| [m], |dv| [m/s]

// The reference trajectory (the monitor's gravity turn from BRAKING entry) in the plot's
// coordinates, placed once r0 is known; version bumps when it changes.
const reference = { msg: null, key: "", x: [], y: [], version: 0, placed: false };

const plots = {
  altDownrange: new LivePlot($("#plot-alt-downrange"), {
    xLabel: "downrange [km]",
    xRange: () => {
      const [lo, hi] = extent([truthSeries.xmin, truthSeries.xmax], reference.x);
      return [lo, hi];
    },
    series: [
      { label: "altitude [km]", digits: 3 },
      { label: "reference [km]", digits: 3, dash: [6, 4], spanGaps: true },
    ],
    scales: { km: { label: "altitude [km]" } },
    xDigits: 2,
  }),
  speed: new LivePlot($("#plot-speed"), {
    xLabel: "sim time [s]",
    series: [
      { label: "speed [m/s]", digits: 1 },
      { label: "vertical ↓ [m/s]", digits: 2 },
      { label: "horizontal [m/s]", digits: 2 },
    ],
    scales: { mps: { label: "speed [m/s]" } },
  }),
  pitch: new LivePlot($("#plot-pitch"), {
    xLabel: "sim time [s]",
    series: [{ label: "α [deg]", digits: 2 }],
    scales: { deg: { label: "α [deg]" } },
  }),
  throttle: new LivePlot($("#plot-throttle"), {
    xLabel: "sim time [s]",
    series: [
      { label: "throttle [-]", scale: "thr", digits: 3 },
      { label: "thrust from vertical [deg]", scale: "deg", digits: 1 },
    ],
    scales: { thr: { label: "throttle [-]", range: [0, 1.05] }, deg: { label: "direction [deg]" } },
  }),
  navError: new LivePlot($("#plot-nav-error"), {
    xLabel: "sim time [s]",
    series: [
      { label: "|Δr| [m]", scale: "m", digits: 2 },
      { label: "|Δv| [m/s]", scale: "mps", digits: 3 },
    ],
    scales: { m: { label: "position [m]" }, mps: { label: "velocity [m/s]" } },
  }),
};

const view = new View3D($("#view-3d"), CAP);
ui.viewExag.addEventListener("change", () => view.setExaggeration(Number(ui.viewExag.value) || 1));
view.setExaggeration(Number(ui.viewExag.value) || 1);
ui.viewFollow.addEventListener("change", () => {
  view.follow = ui.viewFollow.checked;
});
view.follow = ui.viewFollow.checked;
ui.viewFit.addEventListener("click", () => {
  view.autoFit = true;
  view.fit();
  view.render();
});

// ---------------------------------------------------------------------------------------------
// Decoding

/** Value -> short name of every enum in a parsed schema ("PHASE_BRAKING" -> "BRAKING"). */
function enumsOf(defs) {
  const out = {};
  for (const d of defs) {
    if (d.aggregatedKind !== "module" || !Array.isArray(d.definitions) || d.definitions.length === 0) continue;
    if (!d.definitions.every((c) => c.isConstant && typeof c.value === "number")) continue;
    const names = {};
    for (const c of d.definitions) names[c.value] = String(c.name).replace(/^[A-Z]+_/, "");
    out[d.name] = names;
  }
  return out;
}

const enums = {};
for (const [k, v] of Object.entries(FALLBACK_ENUMS)) enums[k] = Object.fromEntries(v.map((n, i) => [i, n]));

function enumName(type, value) {
  const n = enums[type]?.[value];
  return n ?? `#${value}`;
}

/** subscription id -> {topic, reader, handler} */
const subs = new Map();
/** channel id -> subscription id */
const channelSubs = new Map();
/** topic -> subscription (the decoder of that topic) */
const topicSubs = new Map();

function decode(sub, data) {
  try {
    return sub.reader.readMessage(data);
  } catch (e) {
    const n = (pub.decodeErrors[sub.topic] = (pub.decodeErrors[sub.topic] ?? 0) + 1);
    if (n <= 3) log.add(`cannot decode ${sub.topic}: ${e && e.message ? e.message : e}`, "error", simTimeS());
    return null;
  }
}

// ---------------------------------------------------------------------------------------------
// Stream state

let simTimeNs = null; // from Time frames (sim time)
let lastDataNs = null; // newest Message Data log time (sim time)
const simTimeS = () => {
  const ns = simTimeNs ?? lastDataNs;
  return ns == null ? null : ns / 1e9;
};

const latest = {
  truthRaw: null, // {ts, data}
  truthDecodedTs: -1,
  truth: null, // live values computed from the newest truth sample
  upVec: null, // local vertical from the newest decoded truth
  runState: null,
  dataWallMs: 0, // wall time the newest sim time arrived
  finished: false,
  guidance: null,
  guidanceDirty: false,
  thrust: null, // newest decoded thrust command
  navInitialised: null,
  can: null,
  canDirty: false,
};
let r0 = null; // first truth position seen: downrange reference
let n0 = null; // the flight's plane there (r0 x v0): which side of r0 a reference point is on


// The latency probe: the page's arrival time of each TruthState, by sim time, for the probes
const truthArrivalMs = new Map();
const latencyTotal = new Window(2000); // plant's writing -> this page [ms]
const latencyDds = new Window(2000); // plant's writing -> the monitor's receipt [ms]
const latencyMonitor = new Window(2000); // the monitor's receipt -> this page [ms]
const wallMs = () => performance.timeOrigin + performance.now();

// truth samples by sim time, kept briefly, to pair with NavState (decoded on demand)
const truthRaw = new Map();
const pendingNav = new Map(); // nav samples waiting for their truth sample
let navPairs = 0;
let navUnpaired = 0;

const heartbeats = new Map(); // process -> row state

let lastPhase = null;
let lastFlags = null;
let lastGuidanceMessage = null;
let guidanceMsgLogBudget = { t: 0, n: 0 };

// ---------------------------------------------------------------------------------------------
// Handlers (run for every message: keep them cheap)

function onTruth(sub, ts, data) {
  truthArrivalMs.set(ts, wallMs());
  if (truthArrivalMs.size > 4096) truthArrivalMs.delete(truthArrivalMs.keys().next().value);
  truthRaw.set(ts, data);
  if (truthRaw.size > 1024) truthRaw.delete(truthRaw.keys().next().value);
  latest.truthRaw = { ts, data };
  const t = ts / 1e9;
  let m = null;
  const nav = pendingNav.get(ts);
  if (nav) {
    pendingNav.delete(ts);
    m = decode(sub, data);
    if (m) pairNav(ts, nav, m);
  }
  if (truthSeries.due(t)) {
    m = m ?? decode(sub, data);
    if (m) addTruthRow(t, m);
  }
}

function truthDerived(m) {
  const r = m.r_I_m;
  const rn = norm(r);
  const up = [r[0] / rn, r[1] / rn, r[2] / rn];
  const vrel = relativeVelocity(m.v_I_mps, r, run.omega);
  const vUp = dot(vrel, up);
  const horiz = norm([vrel[0] - up[0] * vUp, vrel[1] - up[1] * vUp, vrel[2] - up[2] * vUp]);
  return { r, rn, up, vrel, speed: norm(vrel), vDown: -vUp, horiz, alt: rn - run.R };
}

function addTruthRow(t, m) {
  const d = truthDerived(m);
  if (!Number.isFinite(d.rn) || d.rn <= 0) return;
  if (!r0) {
    r0 = [d.r[0], d.r[1], d.r[2]];
    n0 = cross(r0, Array.from(m.v_I_mps));
  }
  const downrange = run.R * angleBetween(r0, d.r);
  latest.upVec = d.up;
  const altKm = d.alt / 1000;
  truthSeries.push(t, [downrange / 1000, altKm, t, d.speed, d.vDown, d.horiz, d.up[0], d.up[1], d.up[2], altKm]);
}

function onNav(sub, ts, data) {
  const t = ts / 1e9;
  if (!navSeries.due(t)) return;
  const m = decode(sub, data);
  if (!m) return;
  latest.navInitialised = m.initialised;
  if (!m.initialised) return; // no estimate yet: the error is meaningless
  const key = Number(m.header.sim_time_ns);
  const nav = { r: Array.from(m.r_I_m), v: Array.from(m.v_I_mps) };
  const raw = truthRaw.get(key);
  const tsub = topicSubs.get(TOPICS.truth);
  if (raw && tsub) {
    const tm = decode(tsub, raw);
    if (tm) pairNav(key, nav, tm);
  } else {
    pendingNav.set(key, nav);
    if (pendingNav.size > 256) {
      pendingNav.delete(pendingNav.keys().next().value);
      navUnpaired++;
    }
  }
}

function pairNav(ts, nav, tm) {
  const t = ts / 1e9;
  if (!navSeries.due(t)) return;
  navPairs++;
  navSeries.push(t, [t, norm(vsub(nav.r, tm.r_I_m)), norm(vsub(nav.v, tm.v_I_mps))]);
}

function onThrust(sub, ts, data) {
  const t = ts / 1e9;
  if (!thrustSeries.due(t)) return;
  const m = decode(sub, data);
  if (!m) return;
  latest.thrust = m;
  const throttleMode = m.mode === 0;
  const throttle = m.engine_on ? (throttleMode ? m.throttle : null) : 0;
  const up = latest.upVec;
  const u = m.u_thrust_I;
  const dir = up && norm(u) > 0 ? angleBetween(u, up) * DEG : null;
  thrustSeries.push(t, [t, throttle, dir]);
}

function onGuidance(sub, ts, data) {
  const m = decode(sub, data);
  if (!m) return;
  const t = ts / 1e9;
  latest.guidance = m;
  latest.guidanceDirty = true;
  if (m.phase !== lastPhase) {
    const name = enumName("lunar::msg::GuidancePhase", m.phase);
    const before = lastPhase == null ? null : enumName("lunar::msg::GuidancePhase", lastPhase);
    lastPhase = m.phase;
    pub.phase = name;
    setText(ui.phase, name);
    setClass(ui.phase, `phase phase-${name.toLowerCase()}`);
    log.add(before ? `phase ${before} → ${name}` : `phase ${name}`, "phase", t);
  }
  const flags = `${m.armed}|${m.descent_authorised}|${m.safe_mode}`;
  if (flags !== lastFlags) {
    if (lastFlags != null) {
      const [a, d, s] = lastFlags.split("|");
      if (String(m.armed) !== a) log.add(m.armed ? "guidance armed" : "guidance disarmed", "info", t);
      if (String(m.descent_authorised) !== d)
        log.add(m.descent_authorised ? "descent authorised" : "descent authorisation withdrawn", "info", t);
      if (String(m.safe_mode) !== s) log.add(m.safe_mode ? "guidance SAFE MODE" : "guidance left safe mode", m.safe_mode ? "warn" : "info", t);
    }
    lastFlags = flags;
  }
  if (m.message !== lastGuidanceMessage) {
    lastGuidanceMessage = m.message;
    setText(ui.guidanceMessage, m.message || "–");
    ui.guidanceMessage.title = m.message || "";
    // log message changes, at most 4 per second of wall time (a flapping message stays readable)
    const now = performance.now();
    if (now - guidanceMsgLogBudget.t > 1000) guidanceMsgLogBudget = { t: now, n: 0 };
    if (guidanceMsgLogBudget.n++ < 4 && m.message) log.add(`guidance: ${m.message}`, "info", t);
  }
  if (pitchSeries.due(t)) pitchSeries.push(t, [t, m.alpha_deg]);
}

function onHeartbeat(sub, ts, data) {
  const m = decode(sub, data);
  if (!m) return;
  const name = m.process || m.header?.source || "?";
  const prev = heartbeats.get(name);
  const state = enumName("lunar::msg::ProcessState", m.state);
  // A new process id under the same name: the service was restarted (by the bench's restart
  // policy, or by hand); counted and said.
  const restarts = (prev?.restarts ?? 0) + (prev && String(prev.pid) !== String(m.pid) ? 1 : 0);
  if (prev && String(prev.pid) !== String(m.pid)) {
    log.add(`${name} restarted: pid ${prev.pid} → ${m.pid}`, "warn", ts / 1e9);
  }
  if (prev && prev.state !== state) {
    const kind = state === "FAILED" ? "error" : "info";
    log.add(`${name}: ${prev.state} → ${state}${m.info ? ` (${m.info})` : ""}`, kind, ts / 1e9);
  } else if (!prev) {
    log.add(`${name}: ${state}${m.info ? ` (${m.info})` : ""}`, state === "FAILED" ? "error" : "info", ts / 1e9);
  }
  heartbeats.set(name, {
    row: prev?.row ?? null,
    state,
    pid: m.pid,
    restarts,
    wallMs: Number(m.wall_time_ns) / 1e6,
    steps: m.steps,
    overruns: m.overruns,
    errors: m.errors,
    info: m.info,
  });
}

function onCan(sub, ts, data) {
  const m = decode(sub, data);
  if (!m) return;
  if (!latest.can) log.add(`CAN bridge on ${m.can_interface || "?"}`, "info", ts / 1e9);
  latest.can = m;
  latest.canDirty = true;
}

function onTouchdown(sub, ts, data) {
  const m = decode(sub, data);
  if (!m) return;
  const v = showVerdict(m);
  latest.finished = true;
  log.add(`touchdown report: ${v.word} (${v.summary})`, v.kind, ts / 1e9);
}

function onBench(sub, ts, data) {
  const m = decode(sub, data);
  if (!m) return;
  const cmd = enumName("lunar::msg::BenchCommand", m.command);
  let text = `bench command ${cmd} from ${m.header?.source || "?"}`;
  if (cmd === "RETARGET") text += ` (lat ${num(m.lat_deg, 4)}°, lon ${num(m.lon_deg, 4)}°)`;
  log.add(text, "cmd", ts / 1e9);
}

/** The reference trajectory: each new one (BRAKING entry, a retarget) replaces the last. */
function onReference(sub, ts, data) {
  const m = decode(sub, data);
  if (!m || typeof m !== "object") return;
  const key = `${m.t0_ns}|${m.reason}`;
  if (key === reference.key) return; // the monitor sends it again every second
  reference.key = key;
  reference.msg = m;
  reference.placed = false;
  reference.x = [];
  reference.y = [];
  reference.version++;
  const n = Array.isArray(m.r_I_m) ? m.r_I_m.length : 0;
  pub.reference = { reason: String(m.reason ?? ""), ok: m.ok === true, error: m.error ?? null, points: 0, received: n };
  if (m.ok === true) {
    log.add(`reference trajectory: gravity turn at N = ${num(m.N_mps2, 3)} m/s² (${m.reason}), ${n} points`, "info", ts / 1e9);
  } else {
    log.add(`no reference trajectory (${m.reason}): ${m.error ?? "?"}`, "warn", ts / 1e9);
  }
}

/** Places the reference in the plot's coordinates once the first truth position is known. */
function placeReference() {
  if (reference.placed || !reference.msg || reference.msg.ok !== true || !r0) return;
  const { x, y } = referenceInPlot(reference.msg, r0, run.R, n0);
  reference.x = x;
  reference.y = y;
  reference.placed = true;
  reference.version++;
  pub.reference.points = x.length;
  // how far its start lies from the flown path as plotted [km] (the rows are 0.25 s apart)
  const [tx, ty] = truthSeries.cols;
  let gap = Infinity;
  for (let i = 0; i < tx.length; i++) {
    if (tx[i] != null && ty[i] != null) gap = Math.min(gap, Math.hypot(tx[i] - x[0], ty[i] - y[0]));
  }
  pub.reference.startToTruthKm = Number.isFinite(gap) ? gap : null;
}

/** A probe: the wall times of one TruthState the page got just before it. */
function onProbe(sub, ts, data) {
  const m = decode(sub, data);
  if (!m || typeof m !== "object") return;
  const arrived = truthArrivalMs.get(Number(m.sim_time_ns));
  if (arrived == null) {
    pub.probesUnmatched++; // its TruthState was thinned away, or came before the page did
    return;
  }
  const src = Number(m.source_wall_ns) / 1e6;
  const rx = Number(m.receipt_wall_ns) / 1e6;
  if (src > 0) latencyTotal.add(arrived - src);
  if (src > 0 && rx > 0) latencyDds.add(rx - src);
  if (rx > 0) latencyMonitor.add(arrived - rx);
}

const HANDLERS = {
  [TOPICS.reference]: onReference,
  [TOPICS.probe]: onProbe,
  [TOPICS.truth]: onTruth,
  [TOPICS.thrust]: onThrust,
  [TOPICS.nav]: onNav,
  [TOPICS.guidance]: onGuidance,
  [TOPICS.touchdown]: onTouchdown,
  [TOPICS.bench]: onBench,
  [TOPICS.heartbeat]: onHeartbeat,
  [TOPICS.can]: onCan,
};

// ---------------------------------------------------------------------------------------------
// Touchdown verdict

function showVerdict(m) {
  const outcome = enumName("lunar::msg::TouchdownOutcome", m.outcome);
  const L = run.limits;
  const C = run.crash;
  const rows = [];
  let word;
  let kind;
  const within = (v, lim) => !Number.isFinite(lim) || Math.abs(v) <= lim;
  if (outcome === "CONTACT") {
    const crashed = !(
      within(m.vertical_speed_mps, C.vertical) &&
      within(m.horizontal_speed_mps, C.horizontal) &&
      within(m.tilt_deg, C.tilt)
    );
    const inLimits =
      within(m.vertical_speed_mps, L.vertical) &&
      within(m.horizontal_speed_mps, L.horizontal) &&
      within(m.tilt_deg, L.tilt) &&
      within(m.miss_distance_m, L.miss);
    if (crashed) {
      word = "crash";
      kind = "error";
    } else if (inLimits) {
      word = "within limits";
      kind = "ok";
    } else {
      word = "outside limits";
      kind = "warn";
    }
  } else {
    word = `no touchdown: ${outcome.toLowerCase().replace(/_/g, " ")}`;
    kind = "warn";
  }
  const row = (name, v, lim, crash, digits) => {
    const over = Number.isFinite(crash) && Math.abs(v) > crash ? "bad" : Number.isFinite(lim) && Math.abs(v) > lim ? "warn" : "good";
    rows.push([name, num(v, digits), Number.isFinite(lim) ? num(lim, digits) : "–", Number.isFinite(crash) ? num(crash, digits) : "–", over]);
  };
  row("vertical ↓ [m/s]", m.vertical_speed_mps, L.vertical, C.vertical, 2);
  row("horizontal [m/s]", m.horizontal_speed_mps, L.horizontal, C.horizontal, 2);
  row("tilt [deg]", m.tilt_deg, L.tilt, C.tilt, 2);
  row("miss distance [m]", m.miss_distance_m, L.miss, NaN, 1);
  const extra = [
    ["outcome", outcome],
    ["down/cross range error [m]", `${num(m.downrange_error_m, 1)} / ${num(m.crossrange_error_m, 1)}`],
    ["propellant used/left [kg]", `${num(m.propellant_used_kg, 1)} / ${num(m.propellant_left_kg, 1)}`],
    ["time [s]", num(m.time_s, 2)],
    ["altitude [m]", num(m.altitude_m, 2)],
  ];
  const box = ui.verdict;
  box.replaceChildren();
  box.className = `verdict verdict-${kind}`;
  box.append(el("div", "verdict-word", word));
  const table = el("table", "grid-table verdict-values");
  const head = el("tr");
  for (const h of ["at touchdown", "value", "limit", "crash"]) head.append(el("th", null, h));
  table.append(head);
  for (const [name, v, lim, crash, cls] of rows) {
    const tr = el("tr");
    tr.append(el("th", null, name), el("td", cls, v), el("td", null, lim), el("td", null, crash));
    table.append(tr);
  }
  for (const [k, v] of extra) {
    const tr = el("tr");
    const td = el("td", null, v);
    td.colSpan = 3;
    tr.append(el("th", null, k), td);
    table.append(tr);
  }
  box.append(table);
  const summary = `vertical ${num(m.vertical_speed_mps, 2)} m/s, horizontal ${num(m.horizontal_speed_mps, 2)} m/s, tilt ${num(
    m.tilt_deg,
    1,
  )}°, miss ${num(m.miss_distance_m, 0)} m`;
  return { word, kind, summary };
}

// ---------------------------------------------------------------------------------------------
// Live limits

const limitRows = {};
function buildLimitsTable() {
  const t = ui.limits;
  t.replaceChildren();
  const head = el("tr");
  for (const h of ["now", "value", "limit", "crash"]) head.append(el("th", null, h));
  t.append(head);
  for (const [key, label] of [
    ["vertical", "vertical ↓ [m/s]"],
    ["horizontal", "horizontal [m/s]"],
    ["tilt", "tilt [deg]"],
    ["miss", "range to site [m]"],
    ["alt", "altitude [m]"],
  ]) {
    const tr = el("tr");
    const cells = [el("td"), el("td"), el("td")];
    tr.append(el("th", null, label), ...cells);
    t.append(tr);
    limitRows[key] = cells;
  }
}
buildLimitsTable();

function showLimits() {
  const tr = latest.truth;
  const g = latest.guidance;
  const set = (key, value, lim, crash, digits) => {
    const [v, l, c] = limitRows[key];
    setText(v, num(value, digits));
    setText(l, Number.isFinite(lim) ? num(lim, digits) : "–");
    setText(c, Number.isFinite(crash) ? num(crash, digits) : "–");
    let cls = "";
    if (Number.isFinite(value)) {
      if (Number.isFinite(crash) && Math.abs(value) > crash) cls = "bad";
      else if (Number.isFinite(lim) && Math.abs(value) > lim) cls = "warn";
      else if (Number.isFinite(lim) || Number.isFinite(crash)) cls = "good";
    }
    setClass(v, cls);
  };
  set("vertical", tr ? tr.vDown : NaN, run.limits.vertical, run.crash.vertical, 2);
  set("horizontal", tr ? tr.horiz : NaN, run.limits.horizontal, run.crash.horizontal, 2);
  set("tilt", tr ? tr.tilt : NaN, run.limits.tilt, run.crash.tilt, 2);
  set("miss", g ? g.range_to_site_m : NaN, run.limits.miss, NaN, 0);
  set("alt", tr ? tr.alt : NaN, NaN, NaN, 1);
}

// ---------------------------------------------------------------------------------------------
// Panels refreshed by the tick

function showGuidance() {
  const g = latest.guidance;
  if (!g || !latest.guidanceDirty) return;
  latest.guidanceDirty = false;
  const yes = (b) => (b ? "yes" : "no");
  const th = latest.thrust;
  guidanceTable.set([
    ["phase", enumName("lunar::msg::GuidancePhase", g.phase), "strong"],
    ["armed / go / safe mode", `${yes(g.armed)} / ${yes(g.descent_authorised)} / ${yes(g.safe_mode)}`, g.safe_mode ? "bad" : ""],
    ["altitude (nav) [m]", num(g.altitude_m, 1)],
    ["speed (nav) [m/s]", num(g.speed_mps, 2)],
    ["pitch α [deg]", num(g.alpha_deg, 2)],
    ["thrust/mass [m/s²]", num(g.thrust_to_mass_mps2, 3)],
    ["thrust scale [-]", num(g.thrust_scale, 3)],
    ["throttle [-]", th ? (th.engine_on ? (th.mode === 0 ? num(th.throttle, 3) : `${num(th.thrust_N, 0)} N`) : "engine off") : "–"],
    ["range to site [m]", num(g.range_to_site_m, 0)],
    ["crossing angle ψ [deg]", num(g.crossing_angle_deg, 2)],
    ["wait range [m]", num(g.wait_range_m, 0)],
    ["time to go [s]", num(g.time_to_go_s, 1)],
    ["gate altitude [m]", num(g.predicted_gate_altitude_m, 1)],
    ["site lat / lon [deg]", `${num(g.site_lat_deg, 4)} / ${num(g.site_lon_deg, 4)}`],
    ["rejected samples / cmds", `${g.rejected_samples} / ${g.rejected_commands}`, g.rejected_commands > 0 ? "warn" : ""],
    ["IMU gaps", String(g.imu_gaps), g.imu_gaps > 0 ? "warn" : ""],
    ["alt / vel updates", `${g.altimeter_updates} / ${g.velocimeter_updates}`],
    ["rejected innovations", String(g.rejected_innovations)],
    ["message", g.message || "–"],
  ]);
}

function showLatency() {
  if (latencyTotal.count === 0) {
    setText(ui.latency, pub.probesUnmatched > 0 ? `stream latency: ${pub.probesUnmatched} probes unmatched` : "stream latency: no probe yet (a live run sends them; a replay does not)");
    return;
  }
  const t = latencyTotal.summary();
  const d = latencyDds.summary();
  const m = latencyMonitor.summary();
  pub.latency = t;
  pub.latencyParts = { dds: d, monitorToPage: m, probes: latencyTotal.count };
  setText(
    ui.latency,
    `stream latency, plant → this page: p50 ${num(t.p50, 1)} ms, p99 ${num(t.p99, 1)} ms, max ${num(t.max, 1)} ms ` +
      `(last ${t.n} of ${latencyTotal.count} probes; DDS to the monitor p50 ${num(d.p50, 2)} ms, monitor → page p50 ${num(m.p50, 1)} ms)`,
  );
}

function showHealth() {
  showLatency();
  const nowMs = Date.now();
  const names = [...heartbeats.keys()].sort();
  const body = ui.healthRows;
  // rows keyed by process name, created once
  for (const name of names) {
    const h = heartbeats.get(name);
    if (!h.row) {
      const tr = el("tr");
      tr.dataset.process = name;
      const cells = Array.from({ length: 9 }, () => el("td"));
      tr.append(...cells);
      h.row = { tr, cells };
      // keep rows sorted
      const after = [...body.children].find((r) => r.dataset.process > name);
      body.insertBefore(tr, after ?? null);
    }
    const age = (nowMs - h.wallMs) / 1000;
    const c = h.row.cells;
    setText(c[0], name);
    setText(c[1], h.state);
    setClass(c[1], h.state === "FAILED" ? "bad" : h.state === "RUNNING" || h.state === "READY" ? "good" : "warn");
    setText(c[2], String(h.pid));
    setText(c[3], String(h.restarts));
    setClass(c[3], h.restarts > 0 ? "warn" : "");
    setText(c[4], num(age, 1));
    setClass(c[4], age > HEARTBEAT_STALE_S ? (h.state === "STOPPING" ? "warn" : "bad") : "");
    setText(c[5], String(h.steps));
    setText(c[6], String(h.overruns));
    setClass(c[6], h.overruns > 0n ? "warn" : "");
    setText(c[7], String(h.errors));
    setClass(c[7], h.errors > 0n ? "bad" : "");
    setText(c[8], h.info || "");
    c[8].title = h.info || "";
  }
}
let canTable = null;
function showCan() {
  const m = latest.can;
  if (!m || !latest.canDirty) return;
  latest.canDirty = false;
  if (!canTable) {
    ui.can.replaceChildren();
    const t = el("table", "kv can");
    ui.can.append(t);
    canTable = new KvTable(t);
  }
  const e = m.e2e || {};
  const us = (p50, p99) => `${num(p50, 0)} / ${num(p99, 0)}`;
  const bad = (v) => (typeof v === "bigint" ? v > 0n : v > 0) ? "warn" : "";
  canTable.set([
    ["interface", m.can_interface || "?"],
    ["board state", `${m.board_state} ${BOARD_STATES[m.board_state] ?? ""}`.trim(), m.board_state === 3 ? "good" : "warn"],
    ["board heartbeat age [ms]", m.heartbeat_age_ms < 0n ? "never" : String(m.heartbeat_age_ms)],
    ["bus state", `${m.bus_state} ${BUS_STATES[m.bus_state] ?? ""}`.trim(), m.bus_state === 0 ? "good" : "bad"],
    ["bus-off events", String(m.bus_off_events), bad(m.bus_off_events)],
    ["bus load [%]", num(m.bus_load * 100, 1)],
    ["frames to / from board", `${m.frames_to_board} / ${m.frames_from_board}`],
    ["rate to / from [frames/s]", `${num(m.to_board_fps, 0)} / ${num(m.from_board_fps, 0)}`],
    ["E2E ok / ok some lost", `${e.ok} / ${e.ok_some_lost}`],
    ["E2E lost / repeated / wrong seq", `${e.lost} / ${e.repeated} / ${e.wrong_sequence}`, bad((e.lost ?? 0n) + (e.wrong_sequence ?? 0n))],
    ["E2E crc / length / timeouts / unknown", `${e.crc_error} / ${e.wrong_length} / ${e.timeouts} / ${e.unknown_ids}`, bad((e.crc_error ?? 0n) + (e.timeouts ?? 0n))],
    ["board rx ok / crc / seq errors", `${m.board_rx_ok} / ${m.board_crc_errors} / ${m.board_sequence_errors}`, bad(m.board_crc_errors + m.board_sequence_errors)],
    ["cycles sent / published", `${m.cycles_sent} / ${m.cycles_published}`],
    ["cycles held / incomplete", `${m.cycles_held} / ${m.cycles_incomplete}`, bad(m.cycles_incomplete)],
    ["stale / late dropped", `${m.stale_dropped} / ${m.late_dropped}`, bad(m.stale_dropped + m.late_dropped)],
    ["decode / encode errors", `${m.decode_errors} / ${m.encode_errors}`, bad(m.decode_errors + m.encode_errors)],
    ["IMU saturated / tx dropped", `${m.imu_saturated} / ${m.tx_dropped}`, bad(m.tx_dropped)],
    ["kernel drops", String(m.kernel_drops), bad(m.kernel_drops)],
    ["DDS→CAN p50 / p99 [µs]", us(m.dds_to_can_p50_us, m.dds_to_can_p99_us)],
    ["CAN→DDS p50 / p99 [µs]", us(m.can_to_dds_p50_us, m.can_to_dds_p99_us)],
    ["board response p50 / p99 [µs]", us(m.board_response_p50_us, m.board_response_p99_us)],
  ]);
}

let shownSimNs = null;
function showRunState() {
  const ns = simTimeNs ?? lastDataNs;
  const now = performance.now();
  if (ns !== shownSimNs) {
    shownSimNs = ns;
    latest.dataWallMs = now;
  }
  let state;
  if (latest.finished) state = "finished";
  else if (ns == null) state = connected ? "waiting for data" : "–";
  else if (now - latest.dataWallMs < 2000) state = "running";
  else state = "no new data";
  setText(ui.runState, state);
  setClass(ui.runState, state === "running" ? "good" : state === "finished" ? "" : "warn");
  if (state !== latest.runState && ns != null) {
    if (latest.runState != null || state !== "running") log.add(`sim time ${state}`, state === "no new data" ? "warn" : "info", simTimeS());
    latest.runState = state;
  }
}

function updateLiveTruth() {
  const raw = latest.truthRaw;
  if (!raw || raw.ts === latest.truthDecodedTs) return false;
  latest.truthDecodedTs = raw.ts;
  const sub = topicSubs.get(TOPICS.truth);
  if (!sub) return false;
  const m = decode(sub, raw.data);
  if (!m) return false;
  const d = truthDerived(m);
  const xB = rotate(m.q_IB, [1, 0, 0]);
  d.tilt = angleBetween(xB, d.up) * DEG;
  latest.truth = d;
  latest.upVec = d.up;
  return true;
}

// ---------------------------------------------------------------------------------------------
// UI tick

function tick() {
  try {
    const t = simTimeS();
    if (t != null) setText(ui.simTime, t.toFixed(2));
    const truthNew = updateLiveTruth();
    showLimits();
    showRunState();
    showGuidance();
    showHealth();
    showCan();

    let redrawn = false;
    // each plot on its own: one that fails (reported below) does not stop the others
    const redraw = (plot, id, series, cols) => {
      if (plot.drawnStamp === series.stamp) return;
      plot.drawnStamp = series.stamp;
      try {
        plot.setData(cols);
      } catch (e) {
        reportTickError(`${id}: ${e && e.stack ? e.stack : e}`);
      }
      pub.points[id] = plot.points;
      redrawn = true;
    };
    const tc = truthSeries.cols;
    placeReference();
    const altStamp = `${truthSeries.stamp}/${reference.version}`;
    if (plots.altDownrange.drawnStamp !== altStamp) {
      redraw(plots.altDownrange, "plot-alt-downrange", { stamp: altStamp }, withOverlay(tc[0], tc[1], reference.x, reference.y));
    }
    pub.points["plot-alt-downrange"] = tc[0].length; // the truth's rows (the reference: pub.reference)
    redraw(plots.speed, "plot-speed", truthSeries, [tc[2], tc[3], tc[4], tc[5]]);
    redraw(plots.pitch, "plot-pitch", pitchSeries, pitchSeries.cols);
    redraw(plots.throttle, "plot-throttle", thrustSeries, thrustSeries.cols);
    redraw(plots.navError, "plot-nav-error", navSeries, navSeries.cols);

    if (view.ok && (truthNew || view.pathCount !== truthSeries.length || view.pathVersion !== truthSeries.version || view.needsRender)) {
      const lt = latest.truth;
      const lander = lt ? [lt.up[0], lt.up[1], lt.up[2], lt.alt / 1000] : null;
      const g = latest.guidance;
      const lat = g && Number.isFinite(g.site_lat_deg) ? g.site_lat_deg : run.siteLat;
      const lon = g && Number.isFinite(g.site_lon_deg) ? g.site_lon_deg : run.siteLon;
      const rot = run.omega * (t ?? 0);
      const site = Number.isFinite(lat) && Number.isFinite(lon) ? surfacePoint(view.R, lat, lon, rot) : null;
      view.update(truthSeries, 6, lander, site, rot);
      pub.points["view-3d"] = view.pathCount;
      redrawn = true;
    }
    if (redrawn) pub.redraws++;

    // nav samples whose truth never came (older than 2 s of sim time)
    if (pendingNav.size > 0 && lastDataNs != null) {
      for (const k of pendingNav.keys()) {
        if (k < lastDataNs - 2e9) {
          pendingNav.delete(k);
          navUnpaired++;
        } else break;
      }
    }
    const navText = latest.navInitialised === false ? "(nav not initialised)" : navUnpaired > 0 ? `${navPairs} pairs, ${navUnpaired} unpaired` : "";
    setText(ui.navPairs, navText);
  } catch (e) {
    reportTickError(e && e.stack ? e.stack : e);
  }
}
const tickErrors = new Set();
/** A bug in the tick must not stop the console: each distinct error shown once, and on the
 *  browser's console (where a test sees it). */
function reportTickError(what) {
  const text = `console error: ${what}`;
  if (!tickErrors.has(text) && tickErrors.size < 20) {
    tickErrors.add(text);
    log.add(text.split("\n")[0], "error");
    console.error(text);
  }
}
setInterval(tick, TICK_MS);

// ---------------------------------------------------------------------------------------------
// Connection

let client = null;
let commandChannel = null;
let connected = false;
const pendingCommands = []; // names of commands sent, in order, waiting for their status

function setConnection(state) {
  pub.connection = state;
  setText(ui.connection, state);
  setClass(ui.connection, `conn conn-${state}`);
}

function setButtons() {
  const on = connected && commandChannel != null;
  for (const b of [ui.btnArm, ui.btnDescend, ui.btnAbort, ui.btnRetarget]) b.disabled = !on;
}

function connect() {
  setConnection("connecting");
  let ws;
  try {
    ws = new WebSocket(`ws://${location.host}/`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  } catch (e) {
    setConnection("closed");
    log.add(`cannot open the stream: ${e && e.message ? e.message : e}`, "error");
    return;
  }
  client = new FoxgloveClient({ ws });

  client.on("open", () => log.add(`stream open: ws://${location.host}/`, "info"));

  client.on("serverInfo", (info) => {
    connected = true;
    setConnection("connected");
    applyMetadata(info.metadata);
    log.add(`connected to ${info.name ?? "server"} (${(info.capabilities ?? []).join(", ") || "no capabilities"})`, "ok");
    const caps = info.capabilities ?? [];
    const encs = info.supportedEncodings ?? [];
    if (caps.includes("clientPublish") && encs.includes("json")) {
      try {
        commandChannel = client.advertise({ topic: TOPICS.bench, encoding: "json", schemaName: "lunar.OperatorCommand" });
      } catch (e) {
        log.add(`cannot advertise the command channel: ${e && e.message ? e.message : e}`, "error");
      }
    } else {
      log.add("the server takes no client messages (no clientPublish/json): commands disabled", "warn");
    }
    setButtons();
  });

  client.on("advertise", (channels) => {
    for (const ch of channels) {
      if (!Object.prototype.hasOwnProperty.call(HANDLERS, ch.topic) || channelSubs.has(ch.id)) continue;
      let reader;
      if (ch.encoding === "json") {
        const text = new TextDecoder();
        reader = { readMessage: (data) => JSON.parse(text.decode(data)) };
      } else if (ch.encoding !== "cdr") {
        log.add(`${ch.topic}: encoding ${ch.encoding} not supported`, "warn");
        continue;
      }
      if (!reader) {
        try {
          const defs = parseIDL(ch.schema);
          Object.assign(enums, enumsOf(defs));
          reader = new MessageReader(ch.schemaName, defs);
        } catch (e) {
          log.add(`${ch.topic}: cannot use its schema ${ch.schemaName}: ${e && e.message ? e.message : e}`, "error");
          continue;
        }
      }
      try {
        const id = client.subscribe(ch.id);
        const s = { topic: ch.topic, reader, handler: HANDLERS[ch.topic], channelId: ch.id };
        subs.set(id, s);
        channelSubs.set(ch.id, id);
        topicSubs.set(ch.topic, s);
        if (!(ch.topic in pub.counts)) pub.counts[ch.topic] = 0;
      } catch (e) {
        log.add(`cannot subscribe to ${ch.topic}: ${e && e.message ? e.message : e}`, "error");
      }
    }
  });

  client.on("unadvertise", (ids) => {
    for (const cid of ids) {
      const sid = channelSubs.get(cid);
      if (sid == null) continue;
      const s = subs.get(sid);
      subs.delete(sid);
      channelSubs.delete(cid);
      if (s && topicSubs.get(s.topic) === s) topicSubs.delete(s.topic);
      try {
        client.unsubscribe(sid);
      } catch {
        // the connection is going away
      }
      if (s) log.add(`${s.topic} no longer advertised`, "warn");
    }
  });

  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const s = subs.get(subscriptionId);
    if (!s) return;
    pub.counts[s.topic]++;
    const ts = Number(timestamp);
    if (lastDataNs == null || ts > lastDataNs) lastDataNs = ts;
    try {
      s.handler(s, ts, data);
    } catch (e) {
      const n = (pub.decodeErrors[s.topic] = (pub.decodeErrors[s.topic] ?? 0) + 1);
      if (n <= 3) log.add(`${s.topic}: ${e && e.message ? e.message : e}`, "error");
    }
  });

  client.on("time", ({ timestamp }) => {
    simTimeNs = Number(timestamp);
  });

  client.on("status", (st) => {
    const level = Number(st.level);
    const kind = STATUS_KIND[level] ?? "info";
    const text = String(st.message ?? "");
    if (st.id === "command") {
      const cmd = pendingCommands.shift() ?? "command";
      const ok = level === 0 && text.startsWith("accepted");
      setText(ui.commandName, `${cmd}:`);
      setText(ui.commandStatus, text);
      setClass(ui.commandStatus, `cmd-status ${ok ? "ok" : "error"}`);
      log.add(`${cmd}: ${text}`, ok ? "ok" : "error", simTimeS());
    } else {
      log.add(`server${st.id ? ` [${st.id}]` : ""}: ${text}`, kind, simTimeS());
    }
  });

  client.on("removeStatus", () => {});

  let errors = 0;
  client.on("error", (e) => {
    if (++errors <= 5) log.add(`stream error: ${e && e.message ? e.message : e}`, "error");
  });

  client.on("close", (ev) => {
    connected = false;
    commandChannel = null;
    setButtons();
    setConnection("closed");
    closeConfirm();
    const why = ev && (ev.code || ev.reason) ? ` (code ${ev.code}${ev.reason ? `: ${ev.reason}` : ""})` : "";
    log.add(`stream closed${why}: reload the page to reconnect`, "warn");
    if (pendingCommands.length) {
      setText(ui.commandStatus, "no reply: the stream closed");
      setClass(ui.commandStatus, "cmd-status error");
      pendingCommands.length = 0;
    }
  });
}

// ---------------------------------------------------------------------------------------------
// Operator commands

function tokenFromHash() {
  const h = location.hash.startsWith("#") ? location.hash.slice(1) : location.hash;
  if (!h) return null;
  try {
    return new URLSearchParams(h).get("token");
  } catch {
    return null;
  }
}
function fillToken() {
  const t = tokenFromHash();
  if (t != null) ui.token.value = t;
}
fillToken();
window.addEventListener("hashchange", fillToken);

const encoder = new TextEncoder();

function sendCommand(command, extra = {}) {
  if (!client || !connected || commandChannel == null) {
    setText(ui.commandName, `${command}:`);
    setText(ui.commandStatus, "not sent: not connected");
    setClass(ui.commandStatus, "cmd-status error");
    return;
  }
  const body = { command, token: ui.token.value.trim(), ...extra };
  try {
    client.sendMessage(commandChannel, encoder.encode(JSON.stringify(body)));
  } catch (e) {
    setText(ui.commandName, `${command}:`);
    setText(ui.commandStatus, `not sent: ${e && e.message ? e.message : e}`);
    setClass(ui.commandStatus, "cmd-status error");
    return;
  }
  pendingCommands.push(command);
  if (pendingCommands.length > 32) pendingCommands.shift();
  setText(ui.commandName, `${command}:`);
  setText(ui.commandStatus, "sent, waiting for the reply…");
  setClass(ui.commandStatus, "cmd-status pending");
  const where = command === "retarget" ? ` lat ${extra.lat_deg}°, lon ${extra.lon_deg}°` : "";
  log.add(`sent ${command}${where}`, "cmd", simTimeS());
}

$("#controls").addEventListener("submit", (e) => e.preventDefault()); // Enter in an input sends nothing
ui.btnArm.addEventListener("click", () => sendCommand("arm"));
ui.btnDescend.addEventListener("click", () => sendCommand("descend"));
ui.btnRetarget.addEventListener("click", () => {
  const lat = ui.siteLat.valueAsNumber;
  const lon = ui.siteLon.valueAsNumber;
  if (!Number.isFinite(lat) || !Number.isFinite(lon)) {
    setText(ui.commandName, "retarget:");
    setText(ui.commandStatus, "not sent: enter the site latitude and longitude [deg]");
    setClass(ui.commandStatus, "cmd-status error");
    return;
  }
  sendCommand("retarget", { lat_deg: lat, lon_deg: lon });
});

let confirmReturnFocus = null;
function openConfirm() {
  confirmReturnFocus = document.activeElement;
  ui.confirm.hidden = false;
  ui.confirmNo.focus();
}
function closeConfirm() {
  if (ui.confirm.hidden) return;
  ui.confirm.hidden = true;
  if (confirmReturnFocus && typeof confirmReturnFocus.focus === "function") confirmReturnFocus.focus();
}
ui.btnAbort.addEventListener("click", openConfirm);
ui.confirmYes.addEventListener("click", () => {
  closeConfirm();
  sendCommand("abort");
});
ui.confirmNo.addEventListener("click", () => {
  closeConfirm();
  log.add("abort cancelled", "info", simTimeS());
});
ui.confirm.addEventListener("keydown", (e) => {
  if (e.key === "Escape") {
    e.preventDefault();
    closeConfirm();
    log.add("abort cancelled", "info", simTimeS());
  }
});
ui.confirm.addEventListener("click", (e) => {
  if (e.target === ui.confirm) closeConfirm(); // click outside the dialog
});

ui.logClear.addEventListener("click", () => log.clear());

// ---------------------------------------------------------------------------------------------

connect();
