// An independent client of the monitor's live stream: Foxglove's own WebSocket client
// (@foxglove/ws-protocol over ws), the CDR decoded against the advertised IDL schema
// (@foxglove/omgidl-parser + @foxglove/omgidl-serialization), and the same run's recording read
// with @mcap/core for the comparison.
//   node live_check.cjs watch URL TOKEN OUT.json [ABORT_AT_S]
//       subscribes to every channel and decodes every message until the server closes; a
//       second client without the token and the first with a wrong one and an out-of-range
//       site must be refused with the reason; with ABORT_AT_S, sends abort with the token once
//       the stream's time passes it and records when guidance reports its abort phase.
//   node live_check.cjs count URL OUT.json [slow]      (the benchmark's clients, below)
//   node live_check.cjs latency OUT.json RECORDING.mcap
//   node live_check.cjs compare OUT.json RECORDING.mcap
//       every message the client decoded is in the recording with the same values, and on every
//       data topic the client got all the recording has from its first message on.
//   node live_check.cjs counts RECORDING.mcap
//       messages per topic and chunks, as @mcap/core reads them (for lunar-monitor info).
//   node live_check.cjs exportcheck RECORDING.mcap TOPIC FILE.csv
//       lunar-monitor export's CSV: a row per message of TOPIC, each field the decoder's value.
"use strict";
const fs = require("fs");
const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const { McapIndexedReader } = require("@mcap/core");
const fzstd = require("fzstd");

const PHASE_ABORT = 5; // lunar::msg::GuidancePhase
const DATA_TOPICS = [
  "lunar/SimClock", "lunar/TruthState", "lunar/ImuSample", "lunar/AltimeterSample", "lunar/VelocimeterSample",
  "lunar/ThrustCommand", "lunar/NavState", "lunar/GuidanceStatus",
];

function die(msg) {
  console.error(`live_check: ${msg}`);
  process.exit(1);
}

/// A decoded message as canonical JSON: bigints as strings, typed arrays as arrays.
function canonical(v) {
  return JSON.stringify(v, (_k, x) => {
    if (typeof x === "bigint") return x.toString();
    if (ArrayBuffer.isView(x)) return Array.from(x, (e) => (typeof e === "bigint" ? e.toString() : e));
    return x;
  });
}

/// The decoder of a channel: CDR against its IDL (omgidl), or JSON (the monitor's own channels,
/// with a JSON Schema); anything else is a failure.
function readerFor(topic, encoding, schemaEncoding, schemaName, schemaText) {
  if (encoding === "cdr" && schemaEncoding === "omgidl") return new MessageReader(schemaName, parseIDL(schemaText));
  if (encoding === "json" && schemaEncoding === "jsonschema") {
    const schema = JSON.parse(schemaText);
    if (schema.title !== schemaName || schema.type !== "object") die(`channel ${topic}: JSON Schema ${schemaText.slice(0, 200)}`);
    const text = new TextDecoder();
    return { readMessage: (data) => JSON.parse(text.decode(data)) };
  }
  die(`channel ${topic}: ${encoding}/${schemaEncoding}`);
}

function connect(url) {
  return new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
}

/// Publishes one operator command on a new client channel and resolves with the status it got.
function command(client, statuses, body) {
  return new Promise((resolve, reject) => {
    const before = statuses.length;
    const id = client.advertise({ topic: "lunar/BenchControl", encoding: "json", schemaName: "lunar.OperatorCommand" });
    client.sendMessage(id, new TextEncoder().encode(JSON.stringify(body)));
    const t0 = Date.now();
    const poll = setInterval(() => {
      const s = statuses.slice(before).find((x) => x.id === "command");
      if (s) {
        clearInterval(poll);
        resolve(s);
      } else if (Date.now() - t0 > 10000) {
        clearInterval(poll);
        reject(new Error(`no status for command ${JSON.stringify(body)}`));
      }
    }, 10);
  });
}

async function watch(url, token, outFile, abortAtS) {
  const out = {
    serverInfo: null, channels: [], perTopic: {}, messages: [], statuses: [], timeFrames: 0, timeBackwards: 0, lastTimeNs: "0",
    refusals: {}, abortSentAtNs: null, abortAccepted: null, abortPhaseAtNs: null, phases: [], probes: [],
  };
  const client = connect(url);
  const readers = new Map(); // channel id -> {topic, reader}
  const bySub = new Map(); // subscription id -> channel id
  // The abort waits for the refusals (one command at a time: each is matched to its status).
  let abortState = "none";
  let lastPhase = null;

  client.on("error", (e) => die(`client error: ${e.message || e}`));
  client.on("serverInfo", (info) => (out.serverInfo = info));
  client.on("status", (s) => out.statuses.push(s));
  client.on("advertise", (channels) => {
    for (const c of channels) {
      const reader = readerFor(c.topic, c.encoding, c.schemaEncoding, c.schemaName, c.schema);
      readers.set(c.id, { topic: c.topic, reader });
      out.channels.push({ id: c.id, topic: c.topic, schemaName: c.schemaName });
      bySub.set(client.subscribe(c.id), c.id);
    }
  });
  client.on("time", ({ timestamp }) => {
    ++out.timeFrames;
    if (BigInt(timestamp) < BigInt(out.lastTimeNs)) ++out.timeBackwards;
    out.lastTimeNs = timestamp.toString();
    if (abortState === "waiting" && Number(timestamp) >= abortAtS * 1e9) {
      abortState = "sending";
      out.abortSentAtNs = timestamp.toString();
      command(client, out.statuses, { command: "abort", token }).then((s) => {
        out.abortAccepted = s;
        abortState = "sent";
      }, (e) => die(e.message));
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const ch = readers.get(bySub.get(subscriptionId));
    if (!ch) die(`a message on subscription ${subscriptionId}, never made`);
    const value = ch.reader.readMessage(data);
    out.perTopic[ch.topic] = (out.perTopic[ch.topic] || 0) + 1;
    if (DATA_TOPICS.includes(ch.topic)) {
      out.messages.push([ch.topic, timestamp.toString(), canonical(value)]);
    }
    if (ch.topic === "lunar/monitor/StreamProbe" && out.probes.length < 1000) out.probes.push([timestamp.toString(), value]);
    if (ch.topic === "lunar/GuidanceStatus" && value.phase !== lastPhase) {
      lastPhase = value.phase;
      out.phases.push([timestamp.toString(), value.phase]);
      if (value.phase === PHASE_ABORT && out.abortPhaseAtNs === null) out.abortPhaseAtNs = timestamp.toString();
    }
  });
  client.on("open", async () => {
    try {
      // Refused, each with its reason: a wrong token, a site off the sphere, and (another
      // client) no token at all.
      out.refusals.wrongToken = await command(client, out.statuses, { command: "abort", token: token + "x" });
      out.refusals.offSphere = await command(client, out.statuses,
        { command: "retarget", token, lat_deg: 95, lon_deg: 0 });
      const stranger = connect(url);
      const strangerStatuses = [];
      stranger.on("status", (s) => strangerStatuses.push(s));
      stranger.on("error", (e) => die(`stranger: ${e.message || e}`));
      await new Promise((resolve) => stranger.on("open", resolve));
      out.refusals.noToken = await command(stranger, strangerStatuses, { command: "abort" });
      stranger.close();
      if (abortAtS !== undefined) abortState = "waiting";
    } catch (e) {
      die(e.message);
    }
  });
  await new Promise((resolve) => client.on("close", resolve));
  fs.writeFileSync(outFile, JSON.stringify(out));
  const n = out.messages.length;
  console.log(JSON.stringify({ messages: n, perTopic: out.perTopic, timeFrames: out.timeFrames, phases: out.phases }));
}

function fileReadable(path) {
  const fd = fs.openSync(path, "r");
  const size = BigInt(fs.fstatSync(fd).size);
  return {
    size: async () => size,
    read: async (offset, length) => {
      const buf = Buffer.alloc(Number(length));
      fs.readSync(fd, buf, 0, Number(length), Number(offset));
      return new Uint8Array(buf.buffer, buf.byteOffset, buf.length);
    },
  };
}

async function compare(outFile, mcapFile) {
  const live = JSON.parse(fs.readFileSync(outFile, "utf8"));
  const r = await McapIndexedReader.Initialize({
    readable: fileReadable(mcapFile),
    decompressHandlers: { zstd: (b, n) => fzstd.decompress(b, new Uint8Array(Number(n))) },
  });
  const readers = new Map();
  for (const [id, c] of r.channelsById) {
    const s = r.schemasById.get(c.schemaId);
    readers.set(id, {
      topic: c.topic,
      reader: readerFor(c.topic, c.messageEncoding, s.encoding, s.name, new TextDecoder().decode(s.data)),
    });
  }
  // The recording's data messages, as the live client saw them: topic, log time, values.
  const recorded = new Map(); // topic -> [[logTime, canonical], ...] in log-time order
  for await (const m of r.readMessages()) {
    const ch = readers.get(m.channelId);
    if (!DATA_TOPICS.includes(ch.topic)) continue;
    if (!recorded.has(ch.topic)) recorded.set(ch.topic, []);
    recorded.get(ch.topic).push([m.logTime.toString(), canonical(ch.reader.readMessage(m.data))]);
  }
  const liveByTopic = new Map();
  for (const [topic, t, v] of live.messages) {
    if (!liveByTopic.has(topic)) liveByTopic.set(topic, []);
    liveByTopic.get(topic).push([t, v]);
  }
  const report = {};
  for (const topic of DATA_TOPICS) {
    const rec = recorded.get(topic) || [];
    const got = liveByTopic.get(topic) || [];
    if (rec.length === 0) die(`${topic}: nothing recorded`);
    if (got.length === 0) die(`${topic}: nothing received live`);
    // Every live message is a recorded one, value for value.
    const recSet = new Map();
    for (const [t, v] of rec) recSet.set(`${t} ${v}`, (recSet.get(`${t} ${v}`) || 0) + 1);
    for (const [t, v] of got) {
      const k = `${t} ${v}`;
      if (!recSet.get(k)) die(`${topic}: a live message at log time ${t} is not in the recording: ${v.slice(0, 300)}`);
      recSet.set(k, recSet.get(k) - 1);
    }
    // From the client's first message on, it got every one the recording has.
    const first = BigInt(got[0][0]);
    const due = rec.filter(([t]) => BigInt(t) >= first).length;
    if (got.length !== due) die(`${topic}: ${got.length} live messages, the recording has ${due} from log time ${first}`);
    report[topic] = { live: got.length, recorded: rec.length, firstLiveLogTimeNs: first.toString() };
  }
  console.log(JSON.stringify(report));
}

/// A client for the benchmark: subscribes to every channel and decodes every message (or, slow,
/// stops reading its socket half a second after subscribing), and notes when each TruthState
/// arrived (wall clock, ns since the epoch) for the latency against the recording's receipt.
async function count(url, outFile, slow) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const readers = new Map();
  const bySub = new Map();
  const out = { messages: 0, perTopic: {}, truthReceipts: [], statuses: [] };
  const save = () => fs.writeFileSync(outFile, JSON.stringify(out));
  client.on("error", (e) => die(`client error: ${e.message || e}`));
  client.on("status", (s) => out.statuses.push(s));
  client.on("advertise", (channels) => {
    for (const c of channels) {
      readers.set(c.id, { topic: c.topic, reader: readerFor(c.topic, c.encoding, c.schemaEncoding, c.schemaName, c.schema) });
      bySub.set(client.subscribe(c.id), c.id);
    }
    if (slow) {
      setTimeout(() => {
        ws._socket.pause(); // never reads again: the server must thin it, the bench must not care
        setInterval(() => {}, 1000); // a paused socket keeps no event loop alive: this does, until SIGTERM
        save();
      }, 500);
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const recvNs = BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e3)) * 1000n;
    const ch = readers.get(bySub.get(subscriptionId));
    ch.reader.readMessage(data);
    ++out.messages;
    out.perTopic[ch.topic] = (out.perTopic[ch.topic] || 0) + 1;
    if (ch.topic === "lunar/TruthState") out.truthReceipts.push([timestamp.toString(), recvNs.toString()]);
  });
  process.on("SIGTERM", () => {
    save();
    process.exit(0);
  });
  await new Promise((resolve) => client.on("close", resolve));
  save();
}

/// Latency of the stream: each TruthState's arrival at the client against the monitor's receipt
/// of it (the recording's publish time), in ms: median, p99, max.
async function latency(outFile, mcapFile) {
  const live = JSON.parse(fs.readFileSync(outFile, "utf8"));
  const r = await McapIndexedReader.Initialize({
    readable: fileReadable(mcapFile),
    decompressHandlers: { zstd: (b, n) => fzstd.decompress(b, new Uint8Array(Number(n))) },
  });
  const truth = [...r.channelsById].find(([, c]) => c.topic === "lunar/TruthState")[0];
  const published = new Map();
  for await (const m of r.readMessages({ topics: ["lunar/TruthState"] })) {
    if (m.channelId === truth) published.set(m.logTime.toString(), m.publishTime);
  }
  const ms = [];
  for (const [t, recv] of live.truthReceipts) {
    const p = published.get(t);
    if (p !== undefined) ms.push(Number(BigInt(recv) - p) / 1e6);
  }
  ms.sort((a, b) => a - b);
  const q = (f) => (ms.length ? ms[Math.min(ms.length - 1, Math.floor(f * ms.length))] : null);
  console.log(JSON.stringify({ samples: ms.length, median_ms: q(0.5), p99_ms: q(0.99), max_ms: q(1) }));
}

function openRecording(mcapFile) {
  return McapIndexedReader.Initialize({
    readable: fileReadable(mcapFile),
    decompressHandlers: { zstd: (b, n) => fzstd.decompress(b, new Uint8Array(Number(n))) },
  });
}

async function counts(mcapFile) {
  const r = await openRecording(mcapFile);
  const perTopic = {};
  for (const [, c] of r.channelsById) perTopic[c.topic] = 0;
  for await (const m of r.readMessages()) ++perTopic[r.channelsById.get(m.channelId).topic];
  console.log(JSON.stringify({ perTopic, chunks: r.chunkIndexes.length }));
}

/// One CSV line (RFC 4180 quoting) into its fields.
function csvFields(line) {
  const out = [];
  let i = 0;
  while (i <= line.length) {
    if (line[i] === '"') {
      let v = "";
      for (i++; i < line.length; i++) {
        if (line[i] === '"' && line[i + 1] === '"') { v += '"'; i++; }
        else if (line[i] === '"') break;
        else v += line[i];
      }
      out.push(v);
      i += 2; // the closing quote and the comma
    } else {
      const j = line.indexOf(",", i);
      const end = j < 0 ? line.length : j;
      out.push(line.slice(i, end));
      i = end + 1;
    }
  }
  return out;
}

/// The decoded value at a column name: "header.seq", "r_I_m[2]".
function valueAt(obj, column) {
  let v = obj;
  for (const part of column.split(".")) {
    const m = /^([^[]+)((\[\d+\])*)$/.exec(part);
    if (!m) die(`column ${column}: not a field path`);
    v = v[m[1]];
    for (const idx of m[2].matchAll(/\[(\d+)\]/g)) v = v[Number(idx[1])];
  }
  return v;
}

async function exportcheck(mcapFile, topic, csvFile) {
  const r = await openRecording(mcapFile);
  const [id, ch] = [...r.channelsById].find(([, c]) => c.topic === topic) || die(`${topic}: not in the recording`);
  const s = r.schemasById.get(ch.schemaId);
  const reader = new MessageReader(s.name, parseIDL(new TextDecoder().decode(s.data)));
  const lines = fs.readFileSync(csvFile, "utf8").split("\n").filter((l) => l.length > 0);
  const head = csvFields(lines[0]);
  if (head.slice(0, 3).join(",") !== "log_time_ns,publish_time_ns,sequence") die(`CSV header: ${lines[0].slice(0, 200)}`);
  let row = 0;
  let checked = 0;
  for await (const m of r.readMessages({ topics: [topic] })) {
    if (m.channelId !== id) continue;
    ++row;
    if (row >= lines.length) die(`the CSV has ${lines.length - 1} rows, the recording more`);
    const f = csvFields(lines[row]);
    if (f.length !== head.length) die(`row ${row}: ${f.length} fields, the header ${head.length}`);
    if (f[0] !== m.logTime.toString() || f[1] !== m.publishTime.toString() || f[2] !== String(m.sequence)) {
      die(`row ${row}: times/sequence ${f.slice(0, 3)} vs ${m.logTime} ${m.publishTime} ${m.sequence}`);
    }
    const value = reader.readMessage(m.data);
    for (let k = 3; k < head.length; k++) {
      const v = valueAt(value, head[k]);
      let same;
      if (typeof v === "number") same = Number(f[k]) === v || (Number.isNaN(v) && f[k].toLowerCase() === "nan");
      else if (typeof v === "bigint") same = f[k] === v.toString();
      else if (typeof v === "boolean") same = f[k] === String(v);
      else if (typeof v === "string") same = f[k] === v;
      else die(`column ${head[k]}: a ${typeof v} in the decoded message`);
      if (!same) die(`row ${row}, column ${head[k]}: CSV ${f[k]}, decoder ${v}`);
      ++checked;
    }
  }
  if (row !== lines.length - 1) die(`the CSV has ${lines.length - 1} rows, the recording ${row} messages`);
  console.log(JSON.stringify({ rows: row, columns: head.length, valuesChecked: checked }));
}

const [mode, ...args] = process.argv.slice(2);
if (mode === "watch") {
  watch(args[0], args[1], args[2], args[3] === undefined ? undefined : Number(args[3])).catch((e) => die(e.stack));
} else if (mode === "count") {
  count(args[0], args[1], args[2] === "slow").catch((e) => die(e.stack));
} else if (mode === "latency") {
  latency(args[0], args[1]).catch((e) => die(e.stack));
} else if (mode === "compare") {
  compare(args[0], args[1]).catch((e) => die(e.stack));
} else if (mode === "counts") {
  counts(args[0]).catch((e) => die(e.stack));
} else if (mode === "exportcheck") {
  exportcheck(args[0], args[1], args[2]).catch((e) => die(e.stack));
} else {
  die("usage: live_check.cjs watch URL TOKEN OUT.json [ABORT_AT_S] | compare OUT.json RECORDING.mcap |\n" +
      "       count URL OUT.json [slow] | latency OUT.json RECORDING.mcap | counts RECORDING.mcap |\n" +
      "       exportcheck RECORDING.mcap TOPIC FILE.csv");
}
