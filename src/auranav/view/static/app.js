// auranav live view: plain JavaScript and a 2-D canvas, no libraries, nothing from the internet.
// The scene (map, tracks, tags, robots, gains) comes once from /api/scene; frames arrive over
// the WebSocket /api/ws (the newest one only); orders and controls are POSTs to /api/....
"use strict";

const TRAIL_POINTS = 150;      // trail length per robot (frames)
const ARROW_S = 2.0;           // a motor action of v m/s is drawn ARROW_S * v metres long
const ROBOT_RADIUS_M = 0.0495;

const state = {
  scene: null, frame: null, map: null, trails: new Map(), legs: new Map(),
  selected: null, view: null, clock: null,
};

const $ = (id) => document.getElementById(id);

function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") node.className = v; else node.setAttribute(k, v);
  }
  for (const child of children) node.append(child);
  return node;
}

async function getJSON(url) {
  const response = await fetch(url, { cache: "no-store" });
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return response.json();
}

async function post(url, body) {
  const response = await fetch(url, {
    method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body ?? {}),
  });
  let data = {};
  try { data = await response.json(); } catch (e) { data = { error: `HTTP ${response.status}` }; }
  return { status: response.status, data };
}

// --- geometry ------------------------------------------------------------------------------

function setupView() {
  const canvas = $("map");
  const [x0, y0, x1, y1] = state.scene.box_m;
  const width = Math.min(1100, Math.max(600, canvas.parentElement.clientWidth - 4));
  const scale = width / (x1 - x0);
  canvas.width = Math.round(width);
  canvas.height = Math.round((y1 - y0) * scale);
  state.view = { x0, y1, scale };
}

function px(x, y) {
  const v = state.view;
  return [(x - v.x0) * v.scale, (v.y1 - y) * v.scale];
}

function toWorld(cx, cy) {
  const v = state.view;
  return [cx / v.scale + v.x0, v.y1 - cy / v.scale];
}

// --- drawing -------------------------------------------------------------------------------

function drawArrow(ctx, x, y, vx, vy, colour, width) {
  const [sx, sy] = px(x, y);
  const [ex, ey] = px(x + ARROW_S * vx, y + ARROW_S * vy);
  const length = Math.hypot(ex - sx, ey - sy);
  if (length < 1) return;
  const head = Math.min(8, 0.4 * length);
  const angle = Math.atan2(ey - sy, ex - sx);
  ctx.strokeStyle = colour; ctx.fillStyle = colour; ctx.lineWidth = width;
  ctx.beginPath(); ctx.moveTo(sx, sy); ctx.lineTo(ex, ey); ctx.stroke();
  ctx.beginPath();
  ctx.moveTo(ex, ey);
  ctx.lineTo(ex - head * Math.cos(angle - 0.4), ey - head * Math.sin(angle - 0.4));
  ctx.lineTo(ex - head * Math.cos(angle + 0.4), ey - head * Math.sin(angle + 0.4));
  ctx.closePath(); ctx.fill();
}

function polyline(ctx, points) {
  ctx.beginPath();
  points.forEach(([x, y], i) => { const [cx, cy] = px(x, y); if (i) ctx.lineTo(cx, cy); else ctx.moveTo(cx, cy); });
  ctx.stroke();
}

function robotColour(name) {
  const robot = state.scene.robots.find((r) => r.name === name);
  return robot ? robot.colour : "#c800c8";
}

function draw() {
  const canvas = $("map");
  const ctx = canvas.getContext("2d");
  const scene = state.scene;
  ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (state.map) {
    const [ox, oy] = scene.map.origin_m; const [w, h] = scene.map.size_m;
    const [left, top] = px(ox, oy + h);
    ctx.globalAlpha = 0.35;
    ctx.drawImage(state.map, left, top, w * state.view.scale, h * state.view.scale);
    ctx.globalAlpha = 1;
  }
  ctx.lineCap = "round"; ctx.lineJoin = "round";
  ctx.strokeStyle = "#333"; ctx.lineWidth = Math.max(1.5, scene.line_width_m * state.view.scale);
  for (const track of scene.tracks) polyline(ctx, track);
  for (const tag of scene.tags) {
    const [cx, cy] = px(tag.x_m, tag.y_m);
    ctx.fillStyle = tag.station ? "#e69500" : "#b0b0b0";
    ctx.fillRect(cx - 3, cy - 3, 6, 6);
    if (tag.station) {
      ctx.fillStyle = "#444"; ctx.font = "12px system-ui";
      ctx.fillText(tag.station, cx + 6, cy + 14);
    }
  }
  const frame = state.frame;
  if (!frame) return;
  for (const robot of frame.robots) {
    const key = robot.leg && robot.leg.key;
    const leg = key && state.legs.get(key);
    if (leg && leg !== "loading") {
      ctx.strokeStyle = robotColour(robot.name) + "70"; ctx.lineWidth = 6;
      polyline(ctx, leg);
    } else if (key && !leg) {
      state.legs.set(key, "loading");
      getJSON(`/api/leg?key=${encodeURIComponent(key)}`)
        .then((data) => state.legs.set(key, data.points_m))
        .catch(() => state.legs.delete(key));
    }
  }
  for (const robot of frame.robots) {
    const trail = state.trails.get(robot.name) || [];
    ctx.strokeStyle = robotColour(robot.name) + "a0"; ctx.lineWidth = 2;
    if (trail.length > 1) polyline(ctx, trail);
  }
  const radius = Math.max(4, ROBOT_RADIUS_M * state.view.scale);
  for (const robot of frame.robots) {
    const [cx, cy] = px(robot.x_m, robot.y_m);
    const colour = robotColour(robot.name);
    ctx.fillStyle = colour;
    ctx.beginPath(); ctx.arc(cx, cy, radius, 0, 2 * Math.PI); ctx.fill();
    if (state.selected === robot.name) {
      ctx.strokeStyle = "#000"; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(cx, cy, radius + 3, 0, 2 * Math.PI); ctx.stroke();
    }
    const [hx, hy] = px(robot.x_m + ROBOT_RADIUS_M * Math.cos(robot.heading_rad),
      robot.y_m + ROBOT_RADIUS_M * Math.sin(robot.heading_rad));
    ctx.strokeStyle = "#fff"; ctx.lineWidth = Math.max(2, radius / 4);
    ctx.beginPath(); ctx.moveTo(cx, cy); ctx.lineTo(hx, hy); ctx.stroke();
    for (const v of robot.vectors) {
      drawArrow(ctx, robot.x_m, robot.y_m, v.x_mps, v.y_mps,
        scene.schema_colours[v.sender] || "#c800c8", 2);
    }
    drawArrow(ctx, robot.x_m, robot.y_m, robot.sum.x_mps, robot.sum.y_mps, "#000", 3);
    ctx.fillStyle = "#111"; ctx.font = "13px system-ui";
    const hold = robot.hold ? ` (${robot.hold})` : "";
    const label = `${robot.name}: ${robot.state || "–"}${hold}`;
    const width = ctx.measureText(label).width;
    const lx = cx + radius + 3 + width > canvas.width ? cx - radius - 3 - width : cx + radius + 3;
    ctx.fillText(label, lx, cy - radius);
  }
}

// --- panels --------------------------------------------------------------------------------

function fmt(value, digits = 1) {
  return value === null || value === undefined ? "–" : Number(value).toFixed(digits);
}

function renderOrders() {
  // rows are kept and updated in place (keyed by order id): nothing flickers, buttons stay put
  const body = $("orders").querySelector("tbody");
  for (const order of state.frame.orders) {
    const id = String(order.order_id);
    let row = body.querySelector(`tr[data-order="${id}"]`);
    if (!row) {
      const cancel = el("button", { type: "button", class: "cancel" }, "cancel");
      cancel.addEventListener("click", () => cancelOrder(order.order_id));
      row = el("tr", { "data-order": id },
        el("td", {}, id), el("td", {}, order.robot), el("td", {}, order.station),
        el("td", { class: "status" }, ""), el("td", { class: "reason" }, ""), el("td", {}, cancel));
      body.prepend(row);
    }
    if (row.className !== order.status) row.className = order.status;
    const status = row.querySelector("td.status");
    if (status.textContent !== order.status) status.textContent = order.status;
    const reason = row.querySelector("td.reason");
    if (reason.textContent !== order.reason) reason.textContent = order.reason;
    row.querySelector("button").disabled = order.status === "succeeded" || order.status === "failed";
  }
}

function renderTraffic() {
  const items = [];
  for (const r of state.frame.reservations) items.push(el("li", {}, `${r.place}: held by ${r.robot}`));
  for (const robot of state.frame.robots) {
    if (robot.hold) items.push(el("li", {}, `${robot.name} holds: ${robot.hold}`));
    if (robot.note) items.push(el("li", {}, `${robot.name}: ${robot.note}`));
  }
  if (!items.length) items.push(el("li", {}, "no holds, reservations or parking"));
  $("traffic").replaceChildren(...items);
}

function renderRobot() {
  const pane = $("robot-details");
  const robot = state.frame && state.frame.robots.find((r) => r.name === state.selected);
  $("robot-name").textContent = state.selected || "(click one)";
  if (!robot) { pane.replaceChildren(); return; }
  const rows = [
    ["pose", `(${fmt(robot.x_m, 3)}, ${fmt(robot.y_m, 3)}) m, ${fmt(robot.heading_rad * 180 / Math.PI, 0)}°`],
    ["speed", `${fmt(robot.speed_mps, 3)} m/s`],
    ["plan state", robot.state || "–"],
    ["leg", robot.leg ? `${robot.leg.index + 1}/${robot.leg.count} ${robot.leg.kind} ${robot.leg.start_tag} → ${robot.leg.end_tag}` : "–"],
    ["hold", robot.hold || "–"],
    ["detail", robot.detail || "–"],
    ["schemas", robot.vectors.map((v) => `${v.sender} (${fmt(v.x_mps, 3)}, ${fmt(v.y_mps, 3)})`).join(", ") || "none active"],
    ["sum", `(${fmt(robot.sum.x_mps, 3)}, ${fmt(robot.sum.y_mps, 3)}) m/s${robot.interrupted ? " (interrupted)" : ""}`],
    ["feedback", robot.factors.map((f) => `${f.sender} → ${f.recipient}: ${f.factor}`).join(", ") || "none"],
    ["ring", robot.ring_ticks.join(" ") || "–"],
    ["floor", robot.floor_ticks.join(" ") || "–"],
    ["RFID", robot.rfid_tags.join(" ") || "none"],
  ];
  const list = el("dl", {});
  for (const [k, v] of rows) list.append(el("dt", {}, k), el("dd", {}, v));
  const gains = el("details", {}, el("summary", {}, "gains (schema settings)"),
    el("pre", { id: "robot-gains" }, JSON.stringify(state.scene.gains[robot.name] || {}, null, 1)));
  const open = pane.querySelector("details");
  if (open && open.open) gains.open = true;
  pane.replaceChildren(list, gains);
}

function onFrame(frame) {
  state.frame = frame;
  for (const robot of frame.robots) {
    const trail = state.trails.get(robot.name) || [];
    const last = trail[trail.length - 1];
    if (!last || Math.hypot(last[0] - robot.x_m, last[1] - robot.y_m) > 0.005) trail.push([robot.x_m, robot.y_m]);
    if (trail.length > TRAIL_POINTS) trail.shift();
    state.trails.set(robot.name, trail);
  }
  $("clock").textContent = frame.time_s === undefined ? "t = –" : `t = ${frame.time_s.toFixed(1)} s`;
  if (frame.clock) showClock(frame.clock);
  if (frame.error) { $("connection").textContent = `fleet stopped: ${frame.error}`; $("connection").className = "bad"; }
  draw(); renderOrders(); renderTraffic(); renderRobot();
}

function showClock(clock) {
  state.clock = clock;
  $("controls").hidden = !clock.controls;
  $("pause").textContent = clock.paused ? "resume" : "pause";
  const speed = $("speed");
  speedOption(speed, clock.speed);
  if (document.activeElement !== speed) speed.value = String(clock.speed);
}

// Make sure the speed list has an entry for `value` (e.g. `run --view --speed 3`): one made for
// a speed not in the list is kept in order and dropped again when the speed changes.
function speedOption(select, value) {
  const text = String(value);
  for (const option of [...select.options]) {
    if (option.dataset.custom !== undefined && option.value !== text) option.remove();
  }
  if ([...select.options].some((option) => option.value === text)) return;
  const option = el("option", { value: text }, `${text}x`);
  option.dataset.custom = "";
  const after = [...select.options].find((o) => Number(o.value) > value);
  select.insertBefore(option, after || null);
}

// --- commands ------------------------------------------------------------------------------

function message(text, ok) {
  const line = $("order-message");
  line.textContent = text; line.className = ok ? "ok" : "error";
}

async function submitOrder(event) {
  event.preventDefault();
  const robot = $("order-robot").value;
  const station = $("order-station").value.trim();
  const { data } = await post("/api/orders", { robot, station });
  if (data.line) message(data.line, data.ok); else message(data.error || "failed", false);
}

async function cancelOrder(orderId) {
  const { data } = await post(`/api/orders/${orderId}/cancel`);
  if (data.line) message(data.line, data.ok); else message(data.error || "failed", false);
}

async function control(action, value) {
  const { data } = await post("/api/control", value === undefined ? { action } : { action, value });
  if (data.error) message(data.error, false); else showClock(data);
}

// --- start-up ------------------------------------------------------------------------------

function connect() {
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  const socket = new WebSocket(`${scheme}://${location.host}/api/ws`);
  socket.onopen = () => { $("connection").textContent = "live"; $("connection").className = "ok"; };
  socket.onmessage = (event) => onFrame(JSON.parse(event.data));
  socket.onclose = () => {
    $("connection").textContent = "disconnected, retrying…"; $("connection").className = "bad";
    setTimeout(connect, 1000);
  };
}

async function start() {
  const scene = await getJSON("/api/scene");
  state.scene = scene;
  $("scene-name").textContent = `${scene.name} (${scene.world})`;
  for (const robot of scene.robots) $("order-robot").append(el("option", { value: robot.name }, robot.name));
  for (const station of scene.stations) $("stations").append(el("option", { value: station }));
  const legend = $("legend");
  const swatch = (colour) => { const i = el("i", {}); i.style.background = colour; return i; };
  for (const [name, colour] of Object.entries(scene.schema_colours)) {
    legend.append(el("span", {}, swatch(colour), name));
  }
  legend.append(el("span", {}, swatch("#000"), "sum"));
  showClock(scene.clock);
  setupView();
  const image = new Image();
  image.onload = () => { state.map = image; draw(); };
  image.src = scene.map.url;
  $("order-form").addEventListener("submit", submitOrder);
  $("pause").addEventListener("click", () => control(state.clock && state.clock.paused ? "resume" : "pause"));
  $("step").addEventListener("click", () => control("step", 0.1));
  $("speed").addEventListener("change", (e) => control("speed", Number(e.target.value)));
  $("map").addEventListener("click", (event) => {
    if (!state.frame) return;
    const rect = event.target.getBoundingClientRect();
    const sx = event.target.width / rect.width;
    const [x, y] = toWorld((event.clientX - rect.left) * sx, (event.clientY - rect.top) * sx);
    let best = null; let bestD = 0.15;
    for (const robot of state.frame.robots) {
      const d = Math.hypot(robot.x_m - x, robot.y_m - y);
      if (d < bestD) { best = robot.name; bestD = d; }
    }
    state.selected = best; renderRobot(); draw();
  });
  window.addEventListener("resize", () => { setupView(); draw(); });
  draw();
  connect();
}

start().catch((error) => { $("connection").textContent = `error: ${error.message}`; });
