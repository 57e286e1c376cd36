// Conformance of sortie's MAVLink codec (hw/mavlink) against node-mavlink + mavlink-mappings,
// an independent implementation generated from the same common.xml.
//
//   node conformance.js PATH/TO/mavlink_peer_codec
//
// 1. The message table: sortie's ids, names, CRC_EXTRA bytes and field layouts (order, types,
//    array lengths, extension flags) against mavlink-mappings' classes.
// 2. For every message sortie uses, CASES deterministic cases (random values, zeros so that
//    payloads truncate, every third one signed with a random key, link id and timestamp):
//    a. node-mavlink encodes, sortie decodes: every header field and every field value equal;
//    b. sortie encodes the same values: the frame is byte for byte node-mavlink's;
//    c. node-mavlink validates sortie's frame (CRC with CRC_EXTRA, signature) and decodes it to
//       the same values.
// Prints the counts; exits 1 on any mismatch (listing them), 2 on a usage error.
'use strict';

const { spawnSync } = require('child_process');
const {
  minimal, common, MavLinkProtocolV2, MavLinkPacketSignature, x25crc,
} = require('node-mavlink');

const helper = process.argv[2];
if (!helper) {
  console.error('usage: node conformance.js PATH/TO/mavlink_peer_codec');
  process.exit(2);
}
const CASES = 24;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

function run(mode, input) {
  const result = spawnSync(helper, [mode], { input, encoding: 'utf8', maxBuffer: 64 << 20 });
  if (result.status !== 0) {
    console.error(`mavlink_peer_codec ${mode} failed: ${result.stderr || result.error}`);
    process.exit(1);
  }
  return result.stdout.split('\n').filter((line) => line.length > 0);
}

// mulberry32: a fixed seed, so every run checks the same cases.
let seed = 18;
function random() {
  seed = (seed + 0x6D2B79F5) >>> 0;
  let t = seed;
  t = Math.imul(t ^ (t >>> 15), t | 1);
  t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
  return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
}
const randomInt = (n) => Math.floor(random() * n);

const failures = [];
function check(condition, what) {
  if (!condition && failures.length < 1000) failures.push(what);
  return condition;
}

// ---- 1. The table ----------------------------------------------------------------------------
const baseType = (type) => type.replace('[]', '').replace('uint8_t_mavlink_version', 'uint8_t');
const table = run('describe', '').map((line) => {
  const [name, id, crcExtra, minLength, maxLength, ...fields] = line.split(' ');
  return {
    name, id: Number(id), crcExtra: Number(crcExtra), minLength: Number(minLength),
    maxLength: Number(maxLength),
    fields: fields.map((f) => {
      const [fieldName, type, count, kind] = f.split(':');
      return { name: fieldName, type, count: Number(count), extension: kind === 'ext' };
    }),
  };
});
let tableFieldsChecked = 0;
for (const message of table) {
  const clazz = REGISTRY[message.id];
  if (!check(clazz !== undefined, `${message.name}: id ${message.id} unknown to mavlink-mappings`)) continue;
  message.clazz = clazz;
  check(clazz.MSG_NAME === message.name, `${message.name}: mavlink-mappings calls id ${message.id} ${clazz.MSG_NAME}`);
  check(clazz.MAGIC_NUMBER === message.crcExtra, `${message.name}: CRC_EXTRA ${message.crcExtra}, mavlink-mappings ${clazz.MAGIC_NUMBER}`);
  check(clazz.PAYLOAD_LENGTH === message.maxLength, `${message.name}: length ${message.maxLength}, mavlink-mappings ${clazz.PAYLOAD_LENGTH}`);
  check(clazz.FIELDS.length === message.fields.length, `${message.name}: ${message.fields.length} fields, mavlink-mappings ${clazz.FIELDS.length}`);
  let offset = 0;
  message.fields.forEach((field, i) => {
    const theirs = clazz.FIELDS[i];
    if (!theirs) return;
    tableFieldsChecked += 1;
    const where = `${message.name}.${field.name}`;
    check(theirs.source === field.name, `${where}: mavlink-mappings has ${theirs.source} at position ${i}`);
    check(baseType(theirs.type) === field.type, `${where}: type ${field.type}, mavlink-mappings ${theirs.type}`);
    check((theirs.length || 1) === field.count, `${where}: count ${field.count}, mavlink-mappings ${theirs.length}`);
    check(theirs.extension === field.extension, `${where}: extension ${field.extension}, mavlink-mappings ${theirs.extension}`);
    check(theirs.offset === offset, `${where}: offset ${offset}, mavlink-mappings ${theirs.offset}`);
    offset += theirs.size * (theirs.length || 1);
  });
  for (const f of message.fields) f.theirs = clazz.FIELDS.find((t) => t.source === f.name);
}

// ---- 2. Cases ---------------------------------------------------------------------------------
function randomElement(type, zero) {
  if (zero) return type === 'uint64_t' ? 0n : 0;
  switch (type) {
    case 'uint8_t': return randomInt(256);
    case 'int8_t': return randomInt(256) - 128;
    case 'uint16_t': return randomInt(65536);
    case 'int16_t': return randomInt(65536) - 32768;
    case 'uint32_t': return randomInt(4294967296);
    case 'int32_t': return randomInt(4294967296) - 2147483648;
    case 'uint64_t': return (BigInt(randomInt(4294967296)) << 32n) | BigInt(randomInt(4294967296));
    case 'float': {
      const magnitude = [1e-3, 1, 1e3, 1e6][randomInt(4)];
      return Math.fround((random() * 2 - 1) * magnitude);
    }
    default: throw new Error(`no generator for ${type}`);
  }
}
function randomValue(field, zeroProbability) {
  if (field.type === 'char') {
    const length = random() < zeroProbability ? 0 : 1 + randomInt(field.count);
    let text = '';
    for (let i = 0; i < length; i++) text += String.fromCharCode(32 + randomInt(95));
    return text;
  }
  if (field.count === 1) return randomElement(field.type, random() < zeroProbability);
  return Array.from({ length: field.count }, () => randomElement(field.type, random() < zeroProbability));
}
const toHex = (buffer) => Buffer.from(buffer).toString('hex');
function format(field, value) {
  if (field.type === 'char') return `hex:${Buffer.from(value, 'latin1').toString('hex')}`;
  return Array.isArray(value) ? value.map(String).join(',') : String(value);
}
function same(field, expected, actual) {
  if (field.type === 'char') return expected === actual;
  const one = (e, a) => (typeof e === 'bigint' ? BigInt(a) === e : Number(a) === e);
  if (Array.isArray(expected)) return expected.length === actual.length && expected.every((e, i) => one(e, actual[i]));
  return one(expected, actual);
}
function parseSortie(field, text) {
  if (field.type === 'char') return Buffer.from(text.slice(4), 'hex').toString('latin1');
  const parse = (t) => (field.type === 'uint64_t' ? BigInt(t) : (field.type === 'float' ? Math.fround(parseFloat(t)) : Number(t)));
  return field.count === 1 ? parse(text) : text.split(',').map(parse);
}

const cases = [];
for (const message of table) {
  if (!message.clazz) continue;
  for (let c = 0; c < CASES; c++) {
    const allZero = c === 0;  // (random zeros make more all-zero payloads in small messages)
    const values = message.fields.map((field, i) => {
      if (allZero) return field.type === 'char' ? '' : randomValue(field, 1.0);
      // Every fourth case zeroes the second half of the fields (trailing zeros truncate).
      const zeroTail = c % 4 === 1 && i >= message.fields.length / 2;
      return randomValue(field, zeroTail ? 1.0 : 0.25);
    });
    const signed = c % 3 === 2;
    const key = Buffer.from(Array.from({ length: 32 }, () => randomInt(256)));
    cases.push({
      message, values, signed, key,
      seq: c & 255, sysid: 1 + randomInt(254), compid: randomInt(256),
      link: randomInt(256), timestamp: randomInt(2 ** 24) * 2 ** 24 + randomInt(2 ** 24),
    });
  }
}

// node-mavlink encodes.
for (const k of cases) {
  const instance = new k.message.clazz();
  k.message.fields.forEach((field, i) => { instance[field.theirs.name] = k.values[i]; });
  const protocol = new MavLinkProtocolV2(k.sysid, k.compid, k.signed ? MavLinkProtocolV2.IFLAG_SIGNED : 0);
  let frame = protocol.serialize(instance, k.seq);
  if (k.signed) {
    frame = Buffer.concat([frame, Buffer.alloc(MavLinkPacketSignature.SIGNATURE_LENGTH)]);
    const signature = new MavLinkPacketSignature(frame);
    signature.linkId = k.link;
    signature.timestamp = k.timestamp;
    signature.signature = signature.calculate(k.key);
  }
  k.nodeFrame = frame;
}

// a. sortie decodes node-mavlink's frames.
const decoded = run('decode', cases.map((k) => `${toHex(k.nodeFrame)}${k.signed ? ` ${toHex(k.key)}` : ''}\n`).join(''));
let decodeFieldsChecked = 0;
cases.forEach((k, n) => {
  const where = `${k.message.name} case ${n}`;
  const line = decoded[n] || 'ERROR no answer';
  if (!check(!line.startsWith('ERROR'), `${where}: sortie could not decode node-mavlink's frame ${toHex(k.nodeFrame)}: ${line}`)) return;
  const [name, seq, sysid, compid, version, signed, link, timestamp, , ...fields] = line.split(' ');
  check(name === k.message.name && Number(seq) === k.seq && Number(sysid) === k.sysid && Number(compid) === k.compid && version === '2',
    `${where}: header ${line.split(' ').slice(0, 5).join(' ')}`);
  check(signed === (k.signed ? '1' : '0'), `${where}: signed flag`);
  if (k.signed) check(Number(link) === k.link && Number(timestamp) === k.timestamp, `${where}: link id / timestamp ${link} ${timestamp}`);
  k.message.fields.forEach((field, i) => {
    const assignment = fields[i] || '';
    const value = assignment.slice(assignment.indexOf('=') + 1);
    decodeFieldsChecked += 1;
    check(assignment.startsWith(`${field.name}=`) && same(field, k.values[i], parseSortie(field, value)),
      `${where}: ${field.name} sortie decoded ${value}, node-mavlink encoded ${format(field, k.values[i])}`);
  });
});

// node-mavlink's frame of an all-zero payload with the first payload byte kept.
function withOneZeroByte(k) {
  let frame = Buffer.concat([k.nodeFrame.subarray(0, 10), Buffer.from([0, 0, 0])]);
  frame[1] = 1;
  frame.writeUInt16LE(x25crc(frame, 1, 2, k.message.clazz.MAGIC_NUMBER), 11);
  if (k.signed) {
    frame = Buffer.concat([frame, Buffer.alloc(MavLinkPacketSignature.SIGNATURE_LENGTH)]);
    const signature = new MavLinkPacketSignature(frame);
    signature.linkId = k.link;
    signature.timestamp = k.timestamp;
    signature.signature = signature.calculate(k.key);
  }
  return frame;
}

// b. sortie encodes the same values.
const encodeRequests = cases.map((k) => {
  const sign = k.signed ? `${k.link}:${k.timestamp}:${toHex(k.key)}` : '-';
  const assignments = k.message.fields.map((field, i) => `${field.name}=${format(field, k.values[i])}`);
  return `${k.message.name} ${k.seq} ${k.sysid} ${k.compid} ${sign} ${assignments.join(' ')}\n`;
}).join('');
const encoded = run('encode', encodeRequests);
let identicalFrames = 0;
let emptyPayloadDivergences = 0;
let nodeFieldsChecked = 0;
let signedFrames = 0;
cases.forEach((k, n) => {
  const where = `${k.message.name} case ${n}`;
  const hex = encoded[n] || 'ERROR no answer';
  if (!check(!hex.startsWith('ERROR'), `${where}: sortie could not encode: ${hex}`)) return;
  const frame = Buffer.from(hex, 'hex');
  if (hex === toHex(k.nodeFrame)) {
    identicalFrames += 1;
  } else if (k.nodeFrame[1] === 0 && hex === toHex(withOneZeroByte(k))) {
    // An all-zero payload: MAVLink keeps its first byte (mavlink.io, "Payload truncation");
    // node-mavlink sends an empty payload. sortie's frame is node-mavlink's with that one byte
    // (CRC and signature recomputed by node-mavlink), and both decode alike (checked in a and c).
    emptyPayloadDivergences += 1;
  } else {
    check(false, `${where}: frames differ\n  sortie       ${hex}\n  node-mavlink ${toHex(k.nodeFrame)}`);
  }
  if (k.signed) signedFrames += 1;

  // c. node-mavlink validates and decodes sortie's frame.
  const protocol = new MavLinkProtocolV2();
  const header = protocol.header(frame);
  check(header.msgid === k.message.id && header.seq === k.seq && header.sysid === k.sysid && header.compid === k.compid,
    `${where}: node-mavlink reads sortie's header differently`);
  const trim = k.signed ? MavLinkPacketSignature.SIGNATURE_LENGTH + 2 : 2;
  check(x25crc(frame, 1, trim, k.message.clazz.MAGIC_NUMBER) === protocol.crc(frame), `${where}: CRC rejected by node-mavlink`);
  const signature = protocol.signature(frame, header);
  if (k.signed) {
    check(signature !== null && signature.matches(k.key) && signature.linkId === k.link && signature.timestamp === k.timestamp,
      `${where}: signature rejected by node-mavlink`);
  } else {
    check(signature === null, `${where}: unsigned frame carries a signature flag`);
  }
  const data = protocol.data(protocol.payload(frame), k.message.clazz);
  k.message.fields.forEach((field, i) => {
    nodeFieldsChecked += 1;
    check(same(field, k.values[i], data[field.theirs.name]),
      `${where}: ${field.name} node-mavlink decoded ${String(data[field.theirs.name])} from sortie's frame`);
  });
});

const messages = table.filter((m) => m.clazz).length;
console.log(`node-mavlink conformance: ${messages} messages, ${tableFieldsChecked} field definitions checked against mavlink-mappings`);
console.log(`  ${cases.length} cases (${signedFrames} signed): ${decodeFieldsChecked} field values decoded by sortie from node-mavlink frames, ` +
  `${nodeFieldsChecked} decoded by node-mavlink from sortie frames`);
console.log(`  ${identicalFrames} frames byte-identical; ${emptyPayloadDivergences} all-zero payloads where sortie keeps one byte ` +
  'and node-mavlink none (both decoded identically)');
if (failures.length > 0) {
  console.log(`${failures.length} mismatches:`);
  failures.slice(0, 40).forEach((f) => console.log(`  ${f}`));
  process.exit(1);
}
console.log('  no mismatches');
