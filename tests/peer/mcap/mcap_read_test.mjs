// The independent check of `sortie export` (issue 21): @mcap/core reads the MCAP file twice — as
// a stream (every record, CRCs validated) and through its summary and chunk indexes — and every
// channel and message count must match what the trial database holds, queried with sqlite3.
//   node mcap_read_test.mjs FILE.mcap DB CAMPAIGN TRIAL
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";

const [file, db, campaign, trial] = process.argv.slice(2);
const bytes = readFileSync(file);
let failures = 0;
const check = (ok, what) => {
  if (!ok) {
    failures++;
    console.error(`FAIL: ${what}`);
  }
};
const sql = (query) =>
  execFileSync("sqlite3", [db, query], { encoding: "utf8" }).trim();
const where = `campaign_id = ${campaign} AND trial_index = ${trial}`;

// 1. The stream reader: every record in file order, CRCs validated.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));
const channels = new Map();
const schemas = new Map();
const streamCounts = new Map();
let header;
for (let record; (record = stream.nextRecord()); ) {
  if (record.type === "Header") header = record;
  if (record.type === "Schema") schemas.set(record.id, record);
  if (record.type === "Channel") channels.set(record.id, record);
  if (record.type === "Message") {
    const topic = channels.get(record.channelId).topic;
    streamCounts.set(topic, (streamCounts.get(topic) ?? 0) + 1);
    JSON.parse(new TextDecoder().decode(record.data)); // every payload is JSON
  }
}
check(stream.done(), "the stream reader reached the end of the file");
check(header && header.library === "sortie", "Header.library is sortie");

// 2. The indexed reader: summary, statistics and chunk indexes.
const readable = {
  size: async () => BigInt(bytes.byteLength),
  read: async (offset, size) =>
    new Uint8Array(bytes.buffer, bytes.byteOffset + Number(offset), Number(size)),
};
const indexed = await McapIndexedReader.Initialize({ readable });
const indexedCounts = new Map();
for await (const message of indexed.readMessages()) {
  const topic = indexed.channelsById.get(message.channelId).topic;
  indexedCounts.set(topic, (indexedCounts.get(topic) ?? 0) + 1);
}
check(indexed.chunkIndexes.length > 0, "the summary has chunk indexes");
check(indexed.channelsById.size === channels.size, "summary and data list the same channels");

// 3. What the database says there must be.
const topics = [...channels.values()].map((c) => c.topic);
const console_topics = ["/sortie/mission", "/sortie/state", "/sortie/transition",
  "/sortie/rejection", "/sortie/trace", "/sortie/health", "/sortie/pose", "/sortie/scene"];
for (const topic of console_topics) check(topics.includes(topic), `channel ${topic} exists`);
for (const channel of channels.values()) {
  check(channel.messageEncoding === "json", `${channel.topic} is json`);
  const schema = schemas.get(channel.schemaId);
  check(schema && schema.encoding === "jsonschema", `${channel.topic} has a jsonschema`);
  JSON.parse(new TextDecoder().decode(schema.data));
}
const expected = new Map();
expected.set("/sortie/mission", 1);
expected.set("/sortie/trace", Number(sql(`SELECT count(*) FROM transitions WHERE ${where}`)));
expected.set("/sortie/transition", Number(sql(
  `SELECT count(*) FROM transitions WHERE ${where} AND kind IN ('fired', 'retry_exhausted')`)));
expected.set("/sortie/rejection", Number(sql(
  `SELECT count(*) FROM transitions WHERE ${where} AND kind IN ('rejected', 'operator_refused')`)));
expected.set("/sortie/state", Number(sql(
  `SELECT count(*) FROM transitions WHERE ${where} AND to_state IS NOT NULL AND (kind IN ` +
  `('fired', 'retry_exhausted', 'final') OR (kind = 'note' AND event = 'started'))`)));
const sampleRows = sql(`SELECT channel, sample_count FROM trial_samples WHERE ${where}`);
check(sampleRows.length > 0, "the trial has samples in the database");
let sampleCount = 0;
for (const line of sampleRows.split("\n")) {
  const [name, count] = line.split("|");
  if (name === "time") {
    sampleCount = Number(count);
    continue;
  }
  expected.set(`/sortie/samples/${name}`, Number(count));
}
check(sampleCount > 0, "the time channel has samples");
for (const topic of topics) {
  if (!expected.has(topic) && !["/sortie/health", "/sortie/pose", "/sortie/scene"].includes(topic))
    check(false, `unexpected channel ${topic}`);
}
// The feed: one health, pose and scene message per feed period (0.05 s), from the sample times.
const feed = streamCounts.get("/sortie/health") ?? 0;
check(feed > 0 && feed === streamCounts.get("/sortie/pose") &&
      feed === streamCounts.get("/sortie/scene"), "health, pose and scene have one count");
const simTime = Number(sql(`SELECT sim_time FROM trials WHERE ${where}`));
check(feed <= simTime / 0.05 + 1 && feed >= simTime / 0.1 - 1,
      `${feed} feed messages over ${simTime} s at one per 0.05 s feed period or the next sample`);
for (const [topic, count] of expected) {
  check(streamCounts.get(topic) === count || (count === 0 && !streamCounts.has(topic)),
        `${topic}: stream reader ${streamCounts.get(topic)}, database ${count}`);
}
for (const [topic, count] of streamCounts) {
  check(indexedCounts.get(topic) === count,
        `${topic}: indexed reader ${indexedCounts.get(topic)}, stream reader ${count}`);
}
const stats = indexed.statistics;
let total = 0;
for (const count of streamCounts.values()) total += count;
check(stats && Number(stats.messageCount) === total, "Statistics.messageCount is every message");
for (const [id, count] of stats.channelMessageCounts) {
  check(Number(count) === streamCounts.get(channels.get(id).topic),
        `Statistics count of ${channels.get(id).topic}`);
}
console.log(`${file}: ${channels.size} channels, ${total} messages, ` +
            `${indexed.chunkIndexes.length} chunks; ${failures} failures`);
for (const [topic, count] of [...streamCounts].sort()) console.log(`  ${topic} ${count}`);
process.exit(failures === 0 ? 0 : 1);
