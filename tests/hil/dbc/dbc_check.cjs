#!/usr/bin/env node
// The third-party side of the DBC agreement test (dbc_agreement_test.sh), with the npm DBC
// parser candied (pinned in package-lock.json):
//   (a) parses hil/dbc/lunar_hil.dbc and writes what it read as JSON (ids, DLC, transmitter,
//       cycle time, and per signal start bit, length, byte order, sign, scale, offset, min, max,
//       unit, float32, multiplex, receivers, comment, value table) for can_dbc_tool check;
//   (b) decodes every frame the C++ codec encoded (can_dbc_tool frames) and compares each
//       signal's physical value with the codec's. candied's decode knows neither multiplexing nor
//       float signals, so this script applies what its parser read: only the entry whose
//       m<value> matches the multiplexer's value is the frame's, and a signal of dataType
//       'float' (SIG_VALTYPE_ 1) is its raw bits read as an IEEE 754 single.
// usage: node dbc_check.cjs NODE_MODULES_DIR DBC FRAMES_JSON OUT_DBC_JSON
'use strict';
const fs = require('fs');
const path = require('path');

const [modules, dbcPath, framesPath, outPath] = process.argv.slice(2);
if (!outPath) {
  console.error('usage: node dbc_check.cjs NODE_MODULES_DIR DBC FRAMES_JSON OUT_DBC_JSON');
  process.exit(2);
}
const { Dbc, Can } = require(path.join(modules, 'candied'));
const parser = 'candied ' + require(path.join(modules, 'candied', 'package.json')).version;

// ----- (a) the DBC as the parser read it ---------------------------------------------------------
const db = new Dbc().load(fs.readFileSync(dbcPath, 'utf8'));
const messages = [];
let signalCount = 0;
for (const m of db.messages.values()) {
  const cycle = m.attributes.get('GenMsgCycleTime');
  const signals = [];
  for (const s of m.signals.values()) {
    signals.push({
      name: s.name,
      start_bit: s.startBit,
      length: s.length,
      byte_order: s.endian,
      signed: s.signed,
      scale: s.factor,
      offset: s.offset,
      min: s.min,
      max: s.max,
      unit: s.unit,
      float32: s.dataType === 'float',
      mux: s.multiplex || '',
      receivers: s.receivingNodes,
      comment: s.description || '',
      values: s.valueTable ? Object.fromEntries([...s.valueTable].map(([k, v]) => [String(k), v])) : null,
    });
    ++signalCount;
  }
  messages.push({
    id: m.id,
    name: m.name,
    dlc: m.dlc,
    transmitter: m.sendingNode,
    cycle_ms: cycle ? Number(cycle.value) : 0,
    comment: m.description || '',
    signals,
  });
}
const baud = db.attributes.get('Baudrate');
const busType = db.attributes.get('BusType');
fs.writeFileSync(outPath, JSON.stringify({
  parser,
  baudrate: baud ? Number(baud.value) : 0,
  bus_type: busType ? busType.value : '',
  messages,
}, null, 1));
console.log(`dbc_check: ${parser} read ${messages.length} messages, ${signalCount} signals from ${dbcPath}`);

// ----- (b) the codec's frames decoded by the parser ----------------------------------------------
const frames = JSON.parse(fs.readFileSync(framesPath, 'utf8'));
const can = new Can();
can.database = db;
const float32 = (raw) => {
  const view = new DataView(new ArrayBuffer(4));
  view.setUint32(0, raw >>> 0, true);
  return view.getFloat32(0, true);
};
let failures = 0;
let compared = 0;
const fail = (what) => {
  if (failures < 50) console.error('dbc_check: ' + what);
  ++failures;
};
for (const fr of frames) {
  const payload = fr.data.match(/../g).map((h) => parseInt(h, 16));
  const bound = can.decode(can.createFrame(fr.id, payload));
  if (!bound) {
    fail(`frame ${fr.name} (id ${fr.id}) not decoded`);
    continue;
  }
  if (bound.name !== fr.name) fail(`id ${fr.id} is ${bound.name} to the parser, ${fr.name} to the codec`);
  const msg = db.messages.get(bound.name);
  const muxSignal = [...msg.signals.values()].find((s) => s.multiplexer);
  const muxValue = muxSignal ? bound.boundSignals.get(muxSignal.name).rawValue : null;
  const carried = [...msg.signals.values()]
    .filter((s) => !s.multiplex || !s.multiplex.startsWith('m') || s.multiplex === 'm' + muxValue)
    .map((s) => s.name)
    .sort();
  const fromCodec = Object.keys(fr.signals).sort();
  if (carried.join(',') !== fromCodec.join(',')) {
    fail(`${fr.name} ${fr.data}: the parser's signals [${carried}] are not the codec's [${fromCodec}]`);
    continue;
  }
  for (const name of carried) {
    const sig = msg.signals.get(name);
    const bs = bound.boundSignals.get(name);
    const got = sig.dataType === 'float' ? float32(bs.rawValue) : bs.value;
    const want = fr.signals[name];
    const tol = 1e-6 * Math.abs(sig.factor) + 1e-12 * Math.abs(want);
    if (!(Math.abs(got - want) <= tol)) fail(`${fr.name}.${name} of ${fr.data}: parser ${got}, codec ${want}`);
    ++compared;
  }
}
console.log(`dbc_check: decoded ${frames.length} frames of the codec, ${compared} signal values compared: ` +
            `${failures} differences`);
process.exit(failures === 0 ? 0 : 1);
