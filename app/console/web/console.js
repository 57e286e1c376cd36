// sortie's console page: a Foxglove WebSocket client (the @foxglove/ws-protocol package,
// bundled at build time) of the sortie run that serves it. See docs/console.md.
import { FoxgloveClient } from "@foxglove/ws-protocol";

const $ = (id) => document.getElementById(id);
const decoder = new TextDecoder();
const encoder = new TextEncoder();
const params = new URLSearchParams(window.location.search);
$("token").value = params.get("token") ?? "";

// Everything the page knows, readable by tests (window.sortieConsole).
const view = {
  connected: false,
  mission: null,
  state: "",
  transitions: [],  // newest last
  rejections: [],
  statuses: [],
  received: {},     // topic -> messages received
};
window.sortieConsole = view;

const MAX_LIST = 12;
const MAX_TRACE = 200;
const PLOT_SECONDS = 30;
const plotSamples = [];  // {t, pose, reference}

// ---- The machine (SVG rendered by Graphviz at start) ----
const nodesByName = new Map();
const edgesByName = new Map();
fetch("/machine.svg")
  .then((response) => response.text())
  .then((text) => {
    $("machine").innerHTML = text;
    for (const node of $("machine").querySelectorAll("g.node")) {
      const title = node.querySelector("title");
      if (title) nodesByName.set(title.textContent.trim(), node);
    }
    for (const edge of $("machine").querySelectorAll("g.edge")) {
      const title = edge.querySelector("title");
      if (!title) continue;
      const key = title.textContent.trim().replace(/:[a-z]+$/i, "").replace(/:[a-z]+->/i, "->");
      if (!edgesByName.has(key)) edgesByName.set(key, []);
      edgesByName.get(key).push(edge);
    }
    lightMachine();
  })
  .catch(() => { $("machine").textContent = "the machine's drawing is not available"; });

function lightMachine() {
  for (const [name, node] of nodesByName) node.classList.toggle("active", name === view.state);
  for (const edges of edgesByName.values()) {
    for (const edge of edges) edge.classList.remove("recent", "latest");
  }
  const recent = view.transitions.slice(-3);
  recent.forEach((t, i) => {
    for (const edge of edgesByName.get(`${t.from}->${t.to}`) ?? []) {
      edge.classList.add("recent");
      if (i === recent.length - 1) edge.classList.add("latest");
    }
  });
}

// ---- Panels ----
function showState(message) {
  view.state = message.state;
  $("active-state").textContent = message.state;
  $("active-state").dataset.state = message.state;
  $("active-state").dataset.safe = String(message.safe);
  $("parents").textContent = message.parents.length ? `(in ${message.parents.join(", ")})` : "";
  lightMachine();
}

function listItem(text, className) {
  const li = document.createElement("li");
  li.textContent = text;
  if (className) li.className = className;
  const list = $("transitions");
  list.prepend(li);
  while (list.children.length > MAX_LIST) list.lastChild.remove();
}

function showTransition(message) {
  view.transitions.push(message);
  if (view.transitions.length > 100) view.transitions.shift();
  const args = message.arguments.length ? `(${message.arguments.join(", ")})` : "";
  listItem(`${message.time.toFixed(2)} s  ${message.from} --${message.event}${args}--> ${message.to}`);
  lightMachine();
}

function showRejection(message) {
  view.rejections.push(message);
  listItem(`${message.time.toFixed(2)} s  ${message.event} ${message.kind}: ${message.reason}`, "rejected");
}

function showHealth(message) {
  const rows = [[
    "battery", message.battery.ratio > 0.2,
    `${(message.battery.ratio * 100).toFixed(0)} %` + (message.battery.voltage ? `  ${message.battery.voltage.toFixed(2)} V` : ""),
  ]];
  for (const c of message.components) rows.push([c.name, c.ok, c.detail || (c.ok ? "ok" : "fault")]);
  const table = $("health");
  table.replaceChildren(...rows.map(([name, ok, detail]) => {
    const tr = document.createElement("tr");
    const a = document.createElement("td");
    a.textContent = name;
    const b = document.createElement("td");
    b.textContent = detail;
    b.className = ok ? "ok" : "bad";
    tr.append(a, b);
    return tr;
  }));
}

function showTrace(message) {
  const trace = $("trace");
  const atBottom = trace.scrollTop + trace.clientHeight >= trace.scrollHeight - 4;
  trace.append(document.createTextNode(message.line + "\n"));
  while (trace.childNodes.length > MAX_TRACE) trace.firstChild.remove();
  if (atBottom) trace.scrollTop = trace.scrollHeight;
}

function showPose(message) {
  plotSamples.push({ t: message.time, pose: message.pose, reference: message.reference });
  while (plotSamples.length && plotSamples[0].t < message.time - PLOT_SECONDS) plotSamples.shift();
  $("clock").textContent = message.time.toFixed(2);
  schedulePlot();
}

let plotQueued = false;
function schedulePlot() {
  if (plotQueued) return;
  plotQueued = true;
  requestAnimationFrame(() => { plotQueued = false; drawPlot(); });
}

function drawPlot() {
  const canvas = $("plot");
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  if (plotSamples.length < 2) return;
  const t1 = plotSamples[plotSamples.length - 1].t;
  const t0 = Math.max(plotSamples[0].t, t1 - PLOT_SECONDS);
  let lo = Infinity, hi = -Infinity;
  for (const s of plotSamples) {
    for (const p of [s.pose, s.reference]) for (const v of [p.x, p.y, p.z]) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  }
  if (hi - lo < 0.5) { const mid = (hi + lo) / 2; lo = mid - 0.25; hi = mid + 0.25; }
  const X = (t) => 40 + ((t - t0) / Math.max(t1 - t0, 1e-6)) * (canvas.width - 50);
  const Y = (v) => canvas.height - 15 - ((v - lo) / (hi - lo)) * (canvas.height - 25);
  g.fillStyle = "#56607a";
  g.font = "11px sans-serif";
  g.fillText(`${hi.toFixed(2)} m`, 2, 12);
  g.fillText(`${lo.toFixed(2)} m`, 2, canvas.height - 15);
  g.fillText(`${t0.toFixed(1)} s`, 40, canvas.height - 2);
  g.fillText(`${t1.toFixed(1)} s`, canvas.width - 50, canvas.height - 2);
  const colours = { x: "#1565c0", y: "#2e7d32", z: "#c62828" };
  for (const axis of ["x", "y", "z"]) {
    for (const [key, dash] of [["reference", [6, 4]], ["pose", []]]) {
      g.strokeStyle = colours[axis];
      g.setLineDash(dash);
      g.beginPath();
      plotSamples.forEach((s, i) => {
        const x = X(s.t), y = Y(s[key][axis]);
        if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
      });
      g.stroke();
    }
  }
  g.setLineDash([]);
}

// ---- Operator events: a button and a form per declared operator event ----
let client = null;
let operatorChannel = null;

function buildEventForms(mission) {
  const events = mission.events.filter((e) => e.operator);
  // Abort events first: always visible, whatever the state.
  events.sort((a, b) => Number(b.abort) - Number(a.abort));
  $("events").replaceChildren(...events.map((event) => {
    const form = document.createElement("form");
    form.dataset.event = event.name;
    const button = document.createElement("button");
    button.type = "submit";
    button.textContent = event.name;
    if (event.abort || /abort|override/i.test(event.name)) button.className = "abort";
    form.append(button);
    for (const p of event.parameters) {
      const input = document.createElement("input");
      input.name = p.name;
      input.placeholder = p.unit ? `${p.name} (${p.unit})` : `${p.name} (${p.type})`;
      input.title = `${p.name}: ${p.type}${p.unit ? ", " + p.unit : ""}`;
      form.append(input);
    }
    form.addEventListener("submit", (e) => {
      e.preventDefault();
      const args = {};
      for (const p of event.parameters) {
        const value = form.elements[p.name].value.trim();
        // A bare number gets the parameter's unit; anything else goes as typed (e.g. "50 cm").
        args[p.name] = /^-?[0-9.]+$/.test(value) && p.unit ? `${value} ${p.unit}` : value;
      }
      sendEvent(event.name, args);
    });
    return form;
  }));
}

function sendEvent(name, args) {
  if (!client || operatorChannel === null) return;
  const message = { event: name, arguments: args, token: $("token").value.trim() };
  client.sendMessage(operatorChannel, encoder.encode(JSON.stringify(message)));
  $("event-status").textContent = `sent ${name}…`;
  $("event-status").className = "";
}

// ---- The connection ----
const handlers = {
  "/sortie/mission": (m) => {
    view.mission = m;
    $("mission").textContent = m.name;
    buildEventForms(m);
  },
  "/sortie/state": showState,
  "/sortie/transition": showTransition,
  "/sortie/rejection": showRejection,
  "/sortie/health": showHealth,
  "/sortie/trace": showTrace,
  "/sortie/pose": showPose,
  "/sortie/scene": () => {},
};

function connect() {
  const url = `ws://${window.location.host}/`;
  client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const topicOf = new Map();
  client.on("open", () => {
    view.connected = true;
    $("connection").textContent = "live";
    $("connection").className = "";
    operatorChannel = client.advertise({ topic: "/sortie/operator_event", encoding: "json", schemaName: "sortie.OperatorEvent" });
  });
  client.on("advertise", (channels) => {
    for (const channel of channels) {
      if (!(channel.topic in handlers)) continue;
      topicOf.set(client.subscribe(channel.id), channel.topic);
    }
  });
  client.on("message", ({ subscriptionId, data }) => {
    const topic = topicOf.get(subscriptionId);
    if (!topic) return;
    const message = JSON.parse(decoder.decode(data));
    view.received[topic] = (view.received[topic] ?? 0) + 1;
    handlers[topic](message);
  });
  client.on("status", (status) => {
    view.statuses.push(status);
    $("event-status").textContent = status.message;
    $("event-status").className = status.level >= 2 ? "refused" : "";
  });
  client.on("close", () => {
    view.connected = false;
    $("connection").textContent = "disconnected (the run may have ended)";
    $("connection").className = "down";
  });
}
connect();
