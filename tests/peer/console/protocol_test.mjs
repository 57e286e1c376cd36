// The console against a real Foxglove peer: @foxglove/ws-protocol's FoxgloveClient (over the `ws`
// package) talks to console_peer_server (tests/console/console_peer_server.cc), a live console
// of the fixture mission on loopback.
//
//   node protocol_test.mjs PATH/TO/console_peer_server
//
// Checks: every advertised channel is subscribed and one message decoded from each; an operator
// event published with the token is accepted and its transition seen; an undeclared event, and
// one without the token, are refused (status level 2, a refusal on /sortie/rejection).
import { spawn } from "node:child_process";
import assert from "node:assert/strict";
import foxglove from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = foxglove;

const serverPath = process.argv[2];
if (!serverPath) {
  console.error("usage: node protocol_test.mjs PATH/TO/console_peer_server");
  process.exit(2);
}
const TIMEOUT_MS = 30000;
const server = spawn(serverPath, ["--seconds", "600", "--factor", "1"], { stdio: ["ignore", "pipe", "inherit"] });
const failTimer = setTimeout(() => fail(new Error(`no verdict within ${TIMEOUT_MS} ms`)), TIMEOUT_MS);

function fail(error) {
  console.error(`FAIL: ${error.stack ?? error}`);
  server.kill();
  process.exit(1);
}

// Resolves with {url, token} from the server's first lines.
const started = new Promise((resolve, reject) => {
  let text = "";
  server.stdout.on("data", (chunk) => {
    text += chunk;
    const url = /console: (\S+)/.exec(text);
    const token = /token: (\S+)/.exec(text);
    if (url && token) resolve({ url: url[1], token: token[1] });
  });
  server.on("exit", (code) => reject(new Error(`server exited with ${code} before serving`)));
});

// Waits for the first value `predicate` returns (checked on every event), bounded.
function waitFor(description, predicate) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`timed out waiting for ${description}`)), 15000);
    const check = () => {
      const value = predicate();
      if (value) {
        clearTimeout(timer);
        listeners.delete(check);
        resolve(value);
      }
    };
    listeners.add(check);
    check();
  });
}
const listeners = new Set();
const notify = () => { for (const listener of [...listeners]) listener(); };

try {
  const { url, token } = await started;
  const wsUrl = url.replace(/^http/, "ws").replace(/\/\?.*$/, "/");
  const client = new FoxgloveClient({ ws: new WebSocket(wsUrl, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const decoder = new TextDecoder();
  const channels = new Map();  // subscription id -> channel
  const received = new Map();  // topic -> [messages]
  const statuses = [];
  let serverInfo = null;
  client.on("serverInfo", (info) => { serverInfo = info; notify(); });
  client.on("advertise", (list) => {
    for (const channel of list) {
      assert.equal(channel.encoding, "json");
      JSON.parse(channel.schema);  // every schema is a JSON Schema document
      channels.set(client.subscribe(channel.id), channel);
    }
    notify();
  });
  client.on("message", ({ subscriptionId, data }) => {
    const channel = channels.get(subscriptionId);
    assert.ok(channel, `message on unknown subscription ${subscriptionId}`);
    const message = JSON.parse(decoder.decode(data));
    if (!received.has(channel.topic)) received.set(channel.topic, []);
    received.get(channel.topic).push(message);
    notify();
  });
  client.on("status", (status) => { statuses.push(status); notify(); });
  client.on("error", (error) => fail(error));

  await waitFor("serverInfo and advertise", () => serverInfo && channels.size > 0);
  assert.ok(serverInfo.capabilities.includes("clientPublish"));
  const topics = [...channels.values()].map((c) => c.topic).sort();
  assert.deepEqual(topics, ["/sortie/health", "/sortie/mission", "/sortie/pose", "/sortie/rejection",
    "/sortie/scene", "/sortie/state", "/sortie/trace", "/sortie/transition"]);
  const operator = client.advertise({ topic: "/sortie/operator_event", encoding: "json", schemaName: "sortie.OperatorEvent" });
  const publish = (message) => client.sendMessage(operator, new TextEncoder().encode(JSON.stringify(message)));
  const last = (topic) => (received.get(topic) ?? []).at(-1);

  await waitFor("the initial state", () => last("/sortie/state")?.state === "Landed");
  const mission = last("/sortie/mission");
  assert.equal(mission.name, "console_demo");
  assert.ok(mission.events.some((e) => e.name === "Abort" && e.operator && e.abort));

  // Without the token: refused, with the reason, on the status and the rejection channel.
  publish({ event: "Takeoff" });
  await waitFor("the refusal of a token-less event", () =>
    statuses.some((s) => s.level === 2 && s.message.includes("no valid access token")));
  await waitFor("its rejection record", () => (received.get("/sortie/rejection") ?? []).some(
    (r) => r.kind === "refused" && r.event === "Takeoff" && r.reason.includes("access token")));

  // An undeclared event, with the token: refused.
  publish({ event: "Fly", token });
  await waitFor("the refusal of an undeclared event", () =>
    statuses.some((s) => s.level === 2 && s.message.includes("declares no event 'Fly'")));
  await waitFor("its rejection record", () => (received.get("/sortie/rejection") ?? []).some(
    (r) => r.event === "Fly" && r.reason === "mission console_demo declares no event 'Fly'"));

  // A declared operator event with the token: accepted, and the machine moves.
  publish({ event: "Takeoff", token });
  await waitFor("acceptance", () => statuses.some((s) => s.level === 0 && s.message === "operator event accepted"));
  const transition = await waitFor("the Takeoff transition", () => (received.get("/sortie/transition") ?? []).find(
    (t) => t.event === "Takeoff"));
  assert.equal(transition.from, "Landed");
  assert.equal(transition.to, "TakingOff");
  await waitFor("the state TakingOff in its group", () => {
    const state = last("/sortie/state");
    return state?.state === "TakingOff" && state.parents.includes("flying");
  });

  // One message decoded from every channel.
  await waitFor("a message on every channel", () => topics.every((t) => received.has(t)));
  const health = last("/sortie/health");
  assert.ok(health.battery.ratio > 0 && health.battery.ratio <= 1);
  assert.ok(health.components.some((c) => c.name === "tracker"));
  const pose = last("/sortie/pose");
  assert.equal(typeof pose.pose.z, "number");
  assert.equal(typeof pose.reference.z, "number");
  const scene = last("/sortie/scene");
  assert.ok(scene.entities.some((e) => e.id === "robot" && e.frame_id === "world" && e.cubes.length === 1));
  assert.ok((received.get("/sortie/trace") ?? []).some((t) => t.kind === "refused" && t.line.includes("Fly")));

  console.log(`decoded ${[...received.values()].reduce((n, list) => n + list.length, 0)} messages on ${received.size} channels`);
  console.log("1 passed, 0 failed");
  clearTimeout(failTimer);
  client.close();
  server.kill();
  process.exit(0);
} catch (error) {
  fail(error);
}
