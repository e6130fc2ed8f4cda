// The skillbus dashboard page: applies the server's events (a snapshot, then changes) to its
// model and redraws at most once a frame. EventSource reconnects by itself; the server then
// sends a fresh snapshot.
"use strict";

const COLORS = ["#f0643a", "#3ca0f0", "#3ccf73", "#f0b43a", "#b07af0", "#f07ab8", "#7af0e0"];
const model = { namespace: "", processes: new Map(), curves: {}, worlds: {}, skills: new Map(),
                services: [], status: { messages: 0, bad: {}, decimated: 0 } };
let selected = null;
let frames = 0;
// The views to draw again at the next frame: only those whose data changed.
const dirty = new Set(["processes", "learning", "world", "skills", "services", "status"]);
const touch = (...views) => { for (const v of views) dirty.add(v); };

const pkey = (role, instance) => role + "/" + instance;

function apply(ev) {
  switch (ev.type) {
    case "snapshot":
      model.namespace = ev.namespace;
      model.processes = new Map(ev.processes.map(p => [pkey(p.role, p.instance), p]));
      model.curves = ev.curves;
      model.worlds = ev.worlds;
      model.skills = new Map(ev.skills.map(s => [s.id, s]));
      model.services = ev.services;
      model.status = ev.status;
      touch("processes", "learning", "world", "skills", "services");
      break;
    case "process": {
      const k = pkey(ev.process.role, ev.process.instance);
      if (!model.processes.has(k)) ev.process.fresh = Date.now();
      model.processes.set(k, ev.process);
      touch("processes");
      break;
    }
    case "left":
      model.processes.delete(pkey(ev.role, ev.instance));
      touch("processes");
      break;
    case "episode": {
      const c = model.curves[ev.agent] || (model.curves[ev.agent] = []);
      if (!c.length || c[c.length - 1][0] < ev.point[0]) c.push(ev.point);
      else if (!c.some(p => p[0] === ev.point[0])) { c.push(ev.point); c.sort((a, b) => a[0] - b[0]); }
      touch("learning");
      break;
    }
    case "world":
      model.worlds[ev.world.env] = ev.world;
      touch("world", "skills");
      break;
    case "agent": {
      const w = model.worlds[ev.env];
      if (!w) break;
      if (!w.agent || w.agent.episode !== ev.agent.episode) w.trail = [];
      w.trail.push([ev.agent.x, ev.agent.y]);
      if (w.trail.length > 300) w.trail.shift();
      w.agent = ev.agent;
      touch("world");
      break;
    }
    case "skill":
      model.skills.set(ev.skill.id, ev.skill);
      touch("skills");
      break;
    case "service":
      model.services.push(ev.entry);
      if (model.services.length > 50) model.services.shift();
      touch("services");
      break;
    case "status":
      model.status = ev.status;
      break;
  }
  touch("status");
}

function uptime(ms) {
  const s = Math.floor(ms / 1000);
  if (s < 60) return s + "s";
  if (s < 3600) return Math.floor(s / 60) + "m" + String(s % 60).padStart(2, "0") + "s";
  return Math.floor(s / 3600) + "h" + String(Math.floor(s % 3600 / 60)).padStart(2, "0") + "m";
}

function el(tag, attrs, ...kids) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") e.className = v; else if (k.startsWith("data-")) e.setAttribute(k, v);
    else e[k] = v;
  }
  for (const k of kids) e.append(k);
  return e;
}

function renderProcesses() {
  const body = document.querySelector("#processes tbody");
  const rows = [...model.processes.values()].sort((a, b) =>
    (a.role + a.instance).localeCompare(b.role + b.instance));
  body.replaceChildren(...rows.map(p => {
    const i = p.info || {};
    const tr = el("tr", { "data-role": p.role, "data-instance": p.instance },
      el("td", {}, p.role), el("td", {}, p.instance), el("td", {}, i.host || "?"),
      el("td", {}, i.pid ? String(i.pid) : "?"),
      el("td", {}, i.started_ms ? uptime(Date.now() - i.started_ms) : "?"),
      el("td", {}, (i.serves || []).join(", ") || "–"));
    if (p.fresh && Date.now() - p.fresh < 1200) tr.className = "new";
    return tr;
  }));
  if (!rows.length) body.replaceChildren(el("tr", {}, el("td", { class: "empty", colSpan: 6 }, "no process yet")));
}

function axes(ctx, w, h, pad, x0, x1, y0, y1) {
  ctx.strokeStyle = "#273040"; ctx.fillStyle = "#8a94a6"; ctx.font = "11px system-ui";
  ctx.lineWidth = 1;
  for (let k = 0; k <= 4; k++) {
    const y = pad + (h - 2 * pad) * k / 4;
    ctx.beginPath(); ctx.moveTo(pad, y); ctx.lineTo(w - 10, y); ctx.stroke();
    const v = y1 - (y1 - y0) * k / 4;
    ctx.fillText(Math.abs(v) >= 1000 ? v.toExponential(1) : v.toFixed(0), 2, y + 4);
  }
  ctx.fillText("episode " + x0.toFixed(0), pad, h - 4);
  ctx.fillText(x1.toFixed(0), w - 40, h - 4);
}

function renderLearning() {
  const sec = document.getElementById("learning");
  const canvas = sec.querySelector("canvas");
  const ctx = canvas.getContext("2d");
  const W = canvas.width, H = canvas.height, pad = 38;
  ctx.clearRect(0, 0, W, H);
  const agents = Object.keys(model.curves).sort();
  let total = 0, x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const a of agents) for (const [e, r] of model.curves[a]) {
    total++; x0 = Math.min(x0, e); x1 = Math.max(x1, e); y0 = Math.min(y0, r); y1 = Math.max(y1, r);
  }
  sec.dataset.episodes = String(total);
  const legend = sec.querySelector(".legend");
  if (!total) {
    ctx.fillStyle = "#8a94a6"; ctx.fillText("no episode yet", W / 2 - 40, H / 2);
    legend.replaceChildren();
    return;
  }
  if (x1 === x0) x1 = x0 + 1;
  if (y1 === y0) { y1 += 1; y0 -= 1; }
  axes(ctx, W, H, pad, x0, x1, y0, y1);
  const X = e => pad + (W - pad - 10) * (e - x0) / (x1 - x0);
  const Y = r => pad + (H - 2 * pad) * (y1 - r) / (y1 - y0);
  legend.replaceChildren();
  agents.forEach((a, k) => {
    const pts = model.curves[a], color = COLORS[k % COLORS.length];
    ctx.globalAlpha = 0.35; ctx.strokeStyle = color; ctx.lineWidth = 1; ctx.beginPath();
    pts.forEach(([e, r], i) => i ? ctx.lineTo(X(e), Y(r)) : ctx.moveTo(X(e), Y(r)));
    ctx.stroke();
    ctx.globalAlpha = 1; ctx.lineWidth = 2.2; ctx.beginPath();
    let sum = 0;
    pts.forEach(([e, r], i) => {
      sum += r; if (i >= 10) sum -= pts[i - 10][1];
      const m = sum / Math.min(i + 1, 10);
      i ? ctx.lineTo(X(e), Y(m)) : ctx.moveTo(X(e), Y(m));
    });
    ctx.stroke();
    const last = pts[pts.length - 1];
    legend.append(el("span", { "data-agent": a, "data-episodes": String(pts.length) },
      el("b", { style: "background:" + color }), a + ": " + pts.length + " episodes, last return " +
      last[1].toFixed(1) + " in " + last[2] + " steps"));
  });
}

function worldFrame(w) {
  const b = (w.geometry && w.geometry.bounds) || [0, 0, 1, 1];
  return { x0: b[0], y0: b[1], x1: b[2], y1: b[3] };
}

function drawGeometry(ctx, W, H, w, f) {
  const sx = W / (f.x1 - f.x0), sy = H / (f.y1 - f.y0), s = Math.min(sx, sy);
  const P = (x, y) => [(x - f.x0) * s, H - (y - f.y0) * s];
  ctx.fillStyle = "#0c1016"; ctx.fillRect(0, 0, W, H);
  ctx.strokeStyle = "#5b6578"; ctx.lineWidth = 1; ctx.strokeRect(0.5, 0.5, (f.x1 - f.x0) * s - 1, (f.y1 - f.y0) * s - 1);
  ctx.fillStyle = "#3a4456"; ctx.strokeStyle = "#9aa3b5";
  for (const poly of w.geometry.polygons || []) {
    ctx.beginPath();
    poly.points.forEach(([x, y], i) => { const [u, v] = P(x, y); i ? ctx.lineTo(u, v) : ctx.moveTo(u, v); });
    ctx.closePath(); ctx.fill(); ctx.stroke();
  }
  for (const [name, c, r] of w.geometry.circles || []) {
    if (name === "ball") continue;
    const [u, v] = P(c[0], c[1]);
    ctx.beginPath(); ctx.arc(u, v, r * s, 0, 2 * Math.PI);
    ctx.fillStyle = "rgba(60,207,115,0.35)"; ctx.fill(); ctx.strokeStyle = "#3ccf73"; ctx.stroke();
  }
  ctx.font = "10px system-ui";
  for (const ft of w.geometry.features || []) {
    const [u, v] = P(ft.position[0], ft.position[1]);
    ctx.fillStyle = "#3ca0f0"; ctx.fillRect(u - 3, v - 3, 6, 6);
    ctx.fillStyle = "#c6d0e0"; ctx.fillText(ft.kind, u + 5, v - 4);
  }
  return { P, s };
}

function renderWorld() {
  const sec = document.getElementById("world");
  const box = sec.querySelector(".worlds");
  const envs = Object.keys(model.worlds).sort();
  if (!envs.length) { box.replaceChildren(el("p", { class: "empty" }, "no environment with geometry yet")); return; }
  for (const env of envs) {
    let fig = box.querySelector(`figure[data-env="${CSS.escape(env)}"]`);
    if (!fig) {
      fig = el("figure", { "data-env": env }, el("canvas", { width: 360, height: 360 }), el("figcaption"));
      box.querySelector(".empty")?.remove();
      box.append(fig);
    }
    const w = model.worlds[env], f = worldFrame(w);
    const canvas = fig.querySelector("canvas"), ctx = canvas.getContext("2d");
    const aspect = (f.y1 - f.y0) / (f.x1 - f.x0);
    canvas.height = Math.round(canvas.width * aspect);
    const { P, s } = drawGeometry(ctx, canvas.width, canvas.height, w, f);
    if (w.trail && w.trail.length > 1) {
      ctx.strokeStyle = "rgba(240,100,58,0.55)"; ctx.lineWidth = 1.5; ctx.beginPath();
      w.trail.forEach(([x, y], i) => { const [u, v] = P(x, y); i ? ctx.lineTo(u, v) : ctx.moveTo(u, v); });
      ctx.stroke();
    }
    if (w.agent) {
      const ball = (w.geometry.circles || []).find(c => c[0] === "ball");
      const r = Math.max(4, (ball ? ball[2] : (f.x1 - f.x0) * 0.02) * s);
      const [u, v] = P(w.agent.x, w.agent.y);
      ctx.beginPath(); ctx.arc(u, v, r, 0, 2 * Math.PI); ctx.fillStyle = "#f0643a"; ctx.fill();
      if (w.agent.heading !== null && w.agent.heading !== undefined) {
        ctx.strokeStyle = "#ffffff"; ctx.lineWidth = 2; ctx.beginPath(); ctx.moveTo(u, v);
        ctx.lineTo(u + 2 * r * Math.cos(w.agent.heading), v - 2 * r * Math.sin(w.agent.heading)); ctx.stroke();
      }
    }
    fig.querySelector("figcaption").textContent = env + " (" + w.kind + ")" +
      (w.agent ? " — episode " + w.agent.episode + ", step " + w.agent.t : "");
    frames++;
  }
  sec.dataset.frames = String(frames);
}

let treeShape = "";
function renderSkills() {
  const sec = document.getElementById("skills");
  const tree = sec.querySelector(".tree");
  const skills = [...model.skills.values()];
  sec.dataset.count = String(skills.length);
  if (!selected && skills.length) selected = skills[0].id;
  // The tree is rebuilt only when its skills, versions, links or the selection change, so it
  // stays still under a reader's pointer while the rest of the page streams.
  const shape = selected + "|" + skills.map(s => s.id + ":" + s.version + ":" + s.parent).sort().join(",");
  if (shape !== treeShape) { treeShape = shape; buildTree(tree, skills); }
  renderDetail(sec);
}

function buildTree(tree, skills) {
  const kids = new Map();
  for (const s of skills) {
    const p = s.parent && model.skills.has(s.parent) ? s.parent : "";
    if (!kids.has(p)) kids.set(p, []);
    kids.get(p).push(s);
  }
  const build = parent => (kids.get(parent) || []).sort((a, b) => a.id.localeCompare(b.id)).map(s => {
    const label = el("span", { "data-id": s.id }, s.id,
      el("small", { class: "meta" }, s.env + " · " + s.abstraction + " · v" + s.version));
    if (s.id === selected) label.className = "selected";
    const li = el("li", { "data-skill": s.id }, label);
    const sub = build(s.id);
    if (sub.length) li.append(el("ul", {}, ...sub));
    return li;
  });
  const items = build("");
  tree.replaceChildren(...(items.length ? items : [el("li", { class: "empty" }, "no skill yet")]));
}

function renderDetail(sec) {
  const s = model.skills.get(selected);
  const canvas = sec.querySelector(".detail canvas"), ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const pre = sec.querySelector(".detail pre");
  if (!s) { pre.textContent = ""; return; }
  pre.textContent = `${s.name}\nid ${s.id} v${s.version}\nenv ${s.env}, abstraction ${s.abstraction}\n` +
    `parent ${s.parent || "–"}\nby ${s.agent}; tags ${s.tags.join(", ") || "–"}\n${s.note}`;
  const w = model.worlds[s.env];
  if (w) {
    const f = worldFrame(w);
    drawGeometry(ctx, canvas.width, canvas.height, w, f);
  }
  if (s.heatmap) {
    const h = s.heatmap, [x0, y0, x1, y1] = h.bounds;
    const cw = canvas.width / h.n, ch = canvas.height / h.n * ((y1 - y0) / (x1 - x0)) * (canvas.width / canvas.height);
    ctx.fillStyle = "rgba(60,160,240,0.45)";
    for (let r = 0; r < h.n; r++) for (let k = 0; k < h.n; k++)
      if (h.cells[r * h.n + k]) ctx.fillRect(k * cw, canvas.height - (r + 1) * ch, cw + 0.5, ch + 0.5);
    canvas.dataset.heatmap = "drawn";
  }
}

function renderServices() {
  const sec = document.getElementById("services");
  const list = sec.querySelector("ol");
  sec.dataset.count = String(model.services.length);
  if (!model.services.length) { list.replaceChildren(el("li", { class: "empty" }, "no answer yet")); return; }
  list.replaceChildren(...model.services.slice().reverse().map(e => {
    const li = el("li", { "data-service": e.service },
      el("div", { class: "who" }, e.service + " · " + e.instance + " · " + new Date(e.time_ms).toLocaleTimeString()),
      el("div", {}, e.summary));
    if (e.service === "abstraction") for (const r of (e.detail.ranking || []).slice(0, 5))
      li.append(el("div", { class: "bar" }, el("i", { style: "width:" + Math.max(1, 160 * r.posterior) + "px" }),
        r.name + " " + r.posterior.toFixed(3)));
    return li;
  }));
}

function renderStatus(live) {
  const st = document.getElementById("status");
  const bad = Object.entries(model.status.bad || {});
  const nbad = bad.reduce((a, [, n]) => a + n, 0);
  st.dataset.state = live ? "live" : "connecting";
  st.dataset.bad = String(nbad);
  st.textContent = (live ? "live" : "reconnecting…") + " · " + model.status.messages + " messages · " +
    model.status.decimated + " transitions not drawn · " +
    (nbad ? nbad + " undecodable (" + bad.map(([k, n]) => k + ": " + n).join(", ") + ")" : "0 undecodable");
  document.getElementById("namespace").textContent = model.namespace ? "· " + model.namespace : "";
}

let live = false;
const views = { processes: renderProcesses, learning: renderLearning, world: renderWorld,
                skills: renderSkills, services: renderServices, status: () => renderStatus(live) };
function frame() {
  for (const v of [...dirty]) { dirty.delete(v); views[v](); }
  requestAnimationFrame(frame);
}
// Uptimes move on by themselves.
setInterval(() => touch("processes"), 1000);
document.querySelector("#skills .tree").addEventListener("click", e => {
  const id = e.target.closest("span[data-id]")?.dataset.id;
  if (id) { selected = id; touch("skills"); }
});

const source = new EventSource("/events");
source.onopen = () => { live = true; touch("status"); };
source.onerror = () => { live = false; touch("status"); };
source.onmessage = m => { try { apply(JSON.parse(m.data)); } catch (e) { console.error(e); } };
requestAnimationFrame(frame);
