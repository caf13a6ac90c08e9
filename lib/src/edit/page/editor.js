// sam-annotate edit --serve: the page. The server holds the document (so a reload loses
// nothing) and draws the SAM exactly as sam-annotate draw does (/api/overlay.svg); this page
// shows it over the map, hit-tests nodes and edges itself, and sends edit operations.
"use strict";
(function () {
  const token = new URLSearchParams(location.search).get("token") || "";
  const NS = "http://www.w3.org/2000/svg";
  const $ = (id) => document.getElementById(id);
  const view = $("view"), world = $("world"), statusEl = $("status");

  let st = null;            // the server's state
  let mode = "select";
  let sel = { nodes: [], edge: null };  // node ids (first = source); edge {src, dst}
  let junction = null;      // {centre: [x, y], arms: [[x, y], ...]} in map pixels
  let cam = { x: 0, y: 0, z: 1 };       // screen = world * z + (x, y)
  let overlayRev = -1;
  let busy = Promise.resolve();
  let readyResolve;
  const ready = new Promise((r) => { readyResolve = r; });

  // --- server ------------------------------------------------------------------------
  async function api(method, path, body) {
    const opts = { method, headers: { "X-Sam-Token": token } };
    if (body !== undefined) {
      opts.headers["Content-Type"] = "application/json";
      opts.body = JSON.stringify(body);
    }
    let res;
    try {
      res = await fetch(path, opts);
    } catch (e) {
      throw { status: 0, message: "the editor's server is not reachable (did sam-annotate stop?)" };
    }
    let data = null;
    try { data = await res.json(); } catch (e) { data = null; }
    if (!res.ok) throw { status: res.status, message: (data && data.error) || res.statusText };
    return data;
  }
  // Requests run one after another, so that edits apply in the order they were made.
  function queue(fn) {
    busy = busy.then(fn).catch((e) => showError(e.message || String(e)));
    return busy;
  }
  function edit(ops, select) {
    return queue(async () => {
      // The revision this tab last saw: an edit made from a tab that is behind (another tab
      // changed the SAM) is refused, and the tab then shows the SAM as it now is.
      let r;
      try {
        r = await api("POST", "/api/edit", { ops, rev: st.revision });
      } catch (e) {
        if (e.status === 400) { setState(await api("GET", "/api/state")); refreshPanel(); }
        throw e;
      }
      setState(r.state);
      if (select) select(r.created || []);
      refreshPanel();
    });
  }

  function showError(msg) {
    statusEl.textContent = msg;
    statusEl.className = "error";
  }
  function showStatus() {
    if (!st) return;
    statusEl.className = st.dirty ? "dirty" : "";
    statusEl.textContent = (st.dirty ? "unsaved changes" : st.written ? "saved" : "no changes yet, not saved") + " \u2014 " + st.output + " \u2014 " +
      st.nodes.length + " nodes, " + st.edges.length + " edges";
  }

  // --- geometry ----------------------------------------------------------------------
  const nodeById = (id) => st.nodes.find((n) => n.id === id);
  const edgeOf = (a, b) => st.edges.find((e) => e.src === a && e.dst === b);
  // Map pixel (index) -> world (SVG units: pixel i spans [i, i + 1]).
  const W = (v) => v + 0.5;
  function toWorld(evt) {
    const r = view.getBoundingClientRect();
    return [(evt.clientX - r.left - cam.x) / cam.z, (evt.clientY - r.top - cam.y) / cam.z];
  }
  const toPixel = (w) => [w[0] - 0.5, w[1] - 0.5];
  function toScreen(x, y) {  // map pixel -> client coordinates (used by the browser test)
    const r = view.getBoundingClientRect();
    return [r.left + cam.x + W(x) * cam.z, r.top + cam.y + W(y) * cam.z];
  }
  function markerRadius() {
    const u = Math.max(0.8, Math.max(st.map.width, st.map.height) / 1000);
    return 4.2 * u;
  }
  function hitNode(w) {
    const tol = Math.max(markerRadius() * 1.6, 7 / cam.z);
    let best = null, bd = tol;
    for (const n of st.nodes) {
      const d = Math.hypot(W(n.x) - w[0], W(n.y) - w[1]);
      if (d <= bd) { bd = d; best = n; }
    }
    return best;
  }
  function hitEdge(w) {
    const tol = Math.max(3, 6 / cam.z);
    let best = null, bd = tol;
    for (const e of st.edges) {
      const a = nodeById(e.src), b = nodeById(e.dst);
      const ax = W(a.x), ay = W(a.y), bx = W(b.x), by = W(b.y);
      const L2 = (bx - ax) ** 2 + (by - ay) ** 2;
      if (L2 === 0) continue;
      const t = Math.max(0, Math.min(1, ((w[0] - ax) * (bx - ax) + (w[1] - ay) * (by - ay)) / L2));
      // Two-way edges are drawn side by side, each to the right of its direction of travel.
      const nx = -(by - ay) / Math.sqrt(L2), ny = (bx - ax) / Math.sqrt(L2);
      const off = edgeOf(e.dst, e.src) ? 1.5 : 0;
      const d = Math.hypot(ax + t * (bx - ax) + nx * off - w[0], ay + t * (by - ay) + ny * off - w[1]);
      if (d <= bd) { bd = d; best = e; }
    }
    return best;
  }

  // --- drawing -----------------------------------------------------------------------
  function applyCamera() {
    world.setAttribute("transform", `translate(${cam.x} ${cam.y}) scale(${cam.z})`);
  }
  function fit() {
    const r = view.getBoundingClientRect();
    const z = Math.min(r.width / st.map.width, r.height / st.map.height) * 0.98;
    cam = { z, x: (r.width - st.map.width * z) / 2, y: (r.height - st.map.height * z) / 2 };
    applyCamera();
    drawLayers();
  }
  function zoomAt(sx, sy, f) {
    const z = Math.min(64, Math.max(0.05, cam.z * f));
    const k = z / cam.z;
    cam = { z, x: sx - (sx - cam.x) * k, y: sy - (sy - cam.y) * k };
    applyCamera();
    drawLayers();
  }
  function el(name, attrs, parent) {
    const e = document.createElementNS(NS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function clear(g) { while (g.firstChild) g.removeChild(g.firstChild); }

  function refreshOverlay() {
    if (!st || st.revision === overlayRev) return;
    const rev = st.revision;
    const url = `/api/overlay.svg?token=${encodeURIComponent(token)}&rev=${rev}`;
    const img = new Image();
    img.onload = () => {
      if (rev < overlayRev) return;
      overlayRev = rev;
      $("overlay").setAttribute("href", url);
    };
    img.src = url;
  }

  // Selection, validator marks, junction preview: drawn by the page, in world units.
  function drawLayers() {
    if (!st) return;
    const r = markerRadius();
    const px = 1 / cam.z;  // one screen pixel
    const issues = $("issuelayer"), selg = $("selectlayer");
    clear(issues);
    clear(selg);
    for (const i of st.issues) {
      const color = i.severity === "error" ? "#d00000" : "#e69f00";
      if (i.edge && i.nodes.length === 2) {
        const a = nodeById(i.nodes[0]), b = nodeById(i.nodes[1]);
        if (a && b) el("line", { x1: W(a.x), y1: W(a.y), x2: W(b.x), y2: W(b.y), stroke: color, "stroke-width": Math.max(3 * r, 6 * px),
          "stroke-opacity": 0.35, "stroke-linecap": "round" }, issues);
      } else {
        for (const id of i.nodes) {
          const n = nodeById(id);
          if (n) el("circle", { cx: W(n.x), cy: W(n.y), r: Math.max(2.6 * r, 9 * px), fill: color, "fill-opacity": 0.3,
            stroke: color, "stroke-width": Math.max(0.6, 1.5 * px) }, issues);
        }
      }
    }
    if (sel.edge) {
      const a = nodeById(sel.edge.src), b = nodeById(sel.edge.dst);
      if (a && b) el("line", { x1: W(a.x), y1: W(a.y), x2: W(b.x), y2: W(b.y), stroke: "#0072b2", "stroke-width": Math.max(2.2 * r, 5 * px),
        "stroke-opacity": 0.45, "stroke-linecap": "round" }, selg);
    }
    sel.nodes.forEach((id, k) => {
      const n = nodeById(id);
      if (!n) return;
      el("circle", { cx: W(n.x), cy: W(n.y), r: Math.max(2.0 * r, 7 * px), fill: "none", stroke: "#0072b2",
        "stroke-width": Math.max(1, (k === 0 ? 3 : 1.8) * px), "stroke-dasharray": k === 0 ? "none" : `${4 * px} ${2 * px}` }, selg);
    });
    if (junction) {
      const [cx, cy] = junction.centre;
      const d = armDistance();
      el("circle", { cx: W(cx), cy: W(cy), r: d, fill: "none", stroke: "#555", "stroke-dasharray": `${3 * px} ${3 * px}`,
        "stroke-width": px }, selg);
      el("circle", { cx: W(cx), cy: W(cy), r: 3 * px, fill: "#555" }, selg);
      for (const [ax, ay] of junction.arms) {
        const len = Math.hypot(ax - cx, ay - cy) || 1;
        el("line", { x1: W(cx), y1: W(cy), x2: W(ax), y2: W(ay), stroke: "#555", "stroke-width": 1.5 * px }, selg);
        el("circle", { cx: W(cx + (ax - cx) / len * d), cy: W(cy + (ay - cy) / len * d), r: r, fill: "#fff", stroke: "#0072b2",
          "stroke-width": 2 * px }, selg);
      }
    }
  }

  function refreshPanel() {
    if (!st) return;
    showStatus();
    $("undo").disabled = st.undo === 0;
    $("redo").disabled = st.redo === 0;
    const armInput = $("armdist");
    if (document.activeElement !== armInput && !armInput.dataset.user) armInput.value = Math.round(st.arm_distance);
    // Behaviour keys.
    const bk = $("behaviourkeys").firstElementChild;
    bk.innerHTML = st.behaviours.map((b) => `<kbd>${b.key}</kbd>`).join(" ");
    bk.title = st.behaviours.map((b) => `${b.key} = ${b.name}`).join(", ");
    $("behaviourkeys").lastElementChild.innerHTML = st.behaviours
      .map((b) => `<span class="swatch" style="background:${b.color}"></span>${b.key} ${b.name}`).join("<br>") +
      "<br>two nodes selected: add the edge (source first); an edge selected: relabel it";
    // Selection.
    sel.nodes = sel.nodes.filter((id) => nodeById(id));
    if (sel.edge && !edgeOf(sel.edge.src, sel.edge.dst)) sel.edge = null;
    const s = $("selection");
    const bname = (i) => (st.behaviours[i] ? st.behaviours[i].name : "behaviour " + i);
    if (sel.edge) {
      const e = edgeOf(sel.edge.src, sel.edge.dst), rev = edgeOf(sel.edge.dst, sel.edge.src);
      s.textContent = `edge ${e.id}: ${e.src} \u2192 ${e.dst}, ${bname(e.behaviour)}, slot ${e.slot}` +
        (rev ? `; reverse ${rev.id}: ${bname(rev.behaviour)}, slot ${rev.slot}` : "; no reverse edge");
    } else if (sel.nodes.length) {
      s.textContent = sel.nodes.map((id) => {
        const n = nodeById(id);
        return `${n.id} (${n.kind}, ${n.x.toFixed(1)}, ${n.y.toFixed(1)})`;
      }).join("; ");
    } else {
      s.textContent = mode === "junction" ? "Junction helper: click the centre, then a point on each arm; Enter places it."
        : "Nothing selected.";
    }
    updateSuggestion();
    // Validator.
    $("counts").textContent = `(${st.errors} errors, ${st.warnings} warnings)`;
    const ul = $("issues");
    clear(ul);
    if (!st.issues.length) {
      const li = document.createElement("li");
      li.className = "none";
      li.textContent = "valid: no errors, no warnings";
      ul.appendChild(li);
    }
    for (const i of st.issues.slice(0, 500)) {
      const li = document.createElement("li");
      li.className = i.severity;
      li.textContent = `${i.severity}: ${i.where}: ${i.message} [${i.code}]`;
      li.onclick = () => {
        sel = { nodes: i.edge ? [] : i.nodes.slice(), edge: i.edge ? { src: i.nodes[0], dst: i.nodes[1] } : null };
        centreOn(i.nodes);
        refreshPanel();
      };
      ul.appendChild(li);
    }
    drawLayers();
  }

  let suggestKey = "";
  function updateSuggestion() {
    const box = $("suggestion");
    if (sel.nodes.length !== 2) { box.textContent = ""; suggestKey = ""; return; }
    const [a, b] = sel.nodes;
    const key = `${a}>${b}@${st.revision}`;
    if (key === suggestKey) return;
    suggestKey = key;
    api("GET", `/api/suggest?src=${encodeURIComponent(a)}&dst=${encodeURIComponent(b)}`).then((s) => {
      if (suggestKey !== key) return;
      const e = edgeOf(a, b);
      const turn = s.basis === "none" ? "nothing known at " + a :
        `${Math.abs(s.turn_deg).toFixed(0)}\u00b0 ${s.turn_deg >= 0 ? "left" : "right"} of ${s.basis === "arrival" ? "the arrival direction" : "slot " + s.slot + "'s heading"}`;
      box.textContent = (e ? `${a} \u2192 ${b} exists (${st.behaviours[e.behaviour].name}). ` : "") +
        `Geometry suggests ${s.behaviour || "nothing"} (slot ${s.slot}; ${turn})` + (e ? "." : ": press A to add it.");
    }).catch((err) => { box.textContent = err.message; });
  }

  function centreOn(ids) {
    const ns = ids.map(nodeById).filter(Boolean);
    if (!ns.length) return;
    const r = view.getBoundingClientRect();
    const x = ns.reduce((s, n) => s + W(n.x), 0) / ns.length, y = ns.reduce((s, n) => s + W(n.y), 0) / ns.length;
    cam.z = Math.max(cam.z, 2);
    cam.x = r.width / 2 - x * cam.z;
    cam.y = r.height / 2 - y * cam.z;
    applyCamera();
  }

  function setState(s) {
    const first = !st;
    st = s;
    if (first) {
      $("map").setAttribute("href", `/api/map.png?token=${encodeURIComponent(token)}`);
      for (const id of ["map", "overlay", "mapbg"]) {
        $(id).setAttribute("width", st.map.width);
        $(id).setAttribute("height", st.map.height);
      }
      document.title = `sam-annotate edit \u2014 ${st.map.name}`;
      $("title").textContent = `sam-annotate edit \u2014 ${st.map.name} (${st.map.width} \u00d7 ${st.map.height}${st.map.type ? ", " + st.map.type : ""})`;
      fit();
    }
    refreshOverlay();
  }

  // --- actions -----------------------------------------------------------------------
  const withReverse = () => $("reverse").checked;
  function armDistance() {
    const v = parseFloat($("armdist").value);
    return v > 0 ? v : st.arm_distance;
  }
  function setMode(m) {
    mode = m;
    if (m !== "junction") junction = null;
    for (const b of document.querySelectorAll("#modes button")) b.classList.toggle("active", b.dataset.mode === m);
    view.classList.toggle("adding", m !== "select");
    refreshPanel();
  }
  function behaviourKey(b) {
    const name = st.behaviours[b].name;
    if (sel.edge) {
      return edit([{ op: "set-behaviour", src: sel.edge.src, dst: sel.edge.dst, behaviour: name, reverse: withReverse() }]);
    }
    if (sel.nodes.length === 2) {
      const [a, c] = sel.nodes;
      const op = edgeOf(a, c) ? { op: "set-behaviour", src: a, dst: c, behaviour: name, reverse: withReverse() }
        : { op: "add-edge", src: a, dst: c, behaviour: name, reverse: withReverse() };
      return edit([op], () => { sel = { nodes: [], edge: { src: a, dst: c } }; });
    }
    showError(`select two nodes (source first) or an edge, then press ${st.behaviours[b].key}`);
  }
  function acceptSuggestion() {
    if (junction) return placeJunction();
    if (sel.nodes.length !== 2) return showError("select two nodes (source first), then press A");
    const [a, c] = sel.nodes;
    if (edgeOf(a, c)) return showError(`${a} \u2192 ${c} exists already: press a behaviour key to relabel it`);
    edit([{ op: "add-edge", src: a, dst: c, behaviour: "suggest", reverse: withReverse() }], () => { sel = { nodes: [], edge: { src: a, dst: c } }; });
  }
  function placeJunction() {
    if (!junction || junction.arms.length < 2) return showError("junction: click the centre, then at least two arms");
    const j = junction;
    junction = null;
    edit([{ op: "junction", x: j.centre[0], y: j.centre[1], arms: j.arms, distance: armDistance() }],
      (created) => { sel = { nodes: created, edge: null }; });
  }
  function deleteSelection() {
    const ops = [];
    if (sel.edge) ops.push({ op: "delete-edge", src: sel.edge.src, dst: sel.edge.dst, reverse: withReverse() });
    for (const id of sel.nodes) ops.push({ op: "delete-node", id });
    if (!ops.length) return;
    sel = { nodes: [], edge: null };
    edit(ops);
  }
  function toggleKind() {
    if (!sel.nodes.length) return;
    edit(sel.nodes.map((id) => ({ op: "set-kind", id, kind: nodeById(id).kind === "changepoint" ? "destination" : "changepoint" })));
  }
  function undo() { queue(async () => { setState((await api("POST", "/api/undo")).state); refreshPanel(); }); }
  function redo() { queue(async () => { setState((await api("POST", "/api/redo")).state); refreshPanel(); }); }
  function save() {
    return queue(async () => {
      try {
        setState((await api("POST", "/api/save", {})).state);
      } catch (e) {
        if (e.status !== 409) throw e;
        if (!confirm(e.message + "\n\nOverwrite it anyway?")) { showError(e.message); return; }
        setState((await api("POST", "/api/save", { force: true })).state);
      }
      refreshPanel();
    });
  }

  // --- input -------------------------------------------------------------------------
  let press = null;  // {sx, sy, w, node, moved, pan}
  view.addEventListener("mousedown", (evt) => {
    if (!st || (evt.button !== 0 && evt.button !== 1)) return;
    evt.preventDefault();
    const w = toWorld(evt);
    const node = evt.button === 0 && mode !== "junction" ? hitNode(w) : null;
    press = { sx: evt.clientX, sy: evt.clientY, w, node, moved: false, pan: evt.button === 1 || (!node && mode === "select"), cam: { ...cam } };
  });
  window.addEventListener("mousemove", (evt) => {
    if (!press) return;
    const dx = evt.clientX - press.sx, dy = evt.clientY - press.sy;
    if (!press.moved && Math.hypot(dx, dy) < 4) return;
    press.moved = true;
    if (press.pan) {
      cam.x = press.cam.x + dx;
      cam.y = press.cam.y + dy;
      view.classList.add("panning");
      applyCamera();
      return;
    }
    if (press.node && mode === "select") {
      const g = $("draglayer");
      clear(g);
      const w = toWorld(evt), n = press.node, r = markerRadius();
      for (const e of st.edges) {
        const other = e.src === n.id ? e.dst : e.dst === n.id ? e.src : null;
        if (!other) continue;
        const o = nodeById(other);
        el("line", { x1: w[0], y1: w[1], x2: W(o.x), y2: W(o.y), stroke: "#0072b2", "stroke-width": 1.5 / cam.z, "stroke-dasharray": `${4 / cam.z}` }, g);
      }
      el("circle", { cx: w[0], cy: w[1], r: n.kind === "destination" ? 1.55 * r : r, fill: "#fff", stroke: "#0072b2", "stroke-width": 2 / cam.z }, g);
    }
  });
  window.addEventListener("mouseup", (evt) => {
    if (!press) return;
    const p = press;
    press = null;
    view.classList.remove("panning");
    clear($("draglayer"));
    if (p.moved) {
      if (p.node && !p.pan && mode === "select") {
        const [x, y] = toPixel(toWorld(evt));
        edit([{ op: "move", id: p.node.id, x: round(x), y: round(y) }], () => { sel = { nodes: [p.node.id], edge: null }; });
      }
      return;
    }
    click(p.w, evt.shiftKey);
  });
  const round = (v) => Math.round(v * 100) / 100;
  function click(w, shift) {
    if (mode === "junction") {
      const [x, y] = toPixel(w);
      if (!junction) junction = { centre: [round(x), round(y)], arms: [] };
      else junction.arms.push([round(x), round(y)]);
      refreshPanel();
      return;
    }
    const node = hitNode(w);
    if (node) {
      if (shift) {
        sel.edge = null;
        if (sel.nodes.includes(node.id)) sel.nodes = sel.nodes.filter((id) => id !== node.id);
        else sel.nodes.push(node.id);
      } else {
        sel = { nodes: [node.id], edge: null };
      }
      refreshPanel();
      return;
    }
    if (mode === "changepoint" || mode === "destination") {
      const [x, y] = toPixel(w);
      const prev = sel.nodes.length ? sel.nodes[sel.nodes.length - 1] : null;
      // The new node pairs with the one selected before it: press a behaviour key to join them.
      edit([{ op: "add-node", kind: mode, x: round(x), y: round(y) }], (created) => {
        sel = { nodes: prev ? [prev, ...created] : created, edge: null };
      });
      return;
    }
    const e = hitEdge(w);
    sel = e ? { nodes: [], edge: { src: e.src, dst: e.dst } } : { nodes: [], edge: null };
    refreshPanel();
  }
  view.addEventListener("wheel", (evt) => {
    evt.preventDefault();
    const r = view.getBoundingClientRect();
    zoomAt(evt.clientX - r.left, evt.clientY - r.top, Math.exp(-evt.deltaY * 0.0015));
  }, { passive: false });
  window.addEventListener("resize", () => st && drawLayers());

  window.addEventListener("keydown", (evt) => {
    if (!st) return;
    if (evt.target && (evt.target.tagName === "INPUT" || evt.target.tagName === "TEXTAREA")) {
      if (evt.key === "Escape") evt.target.blur();
      return;
    }
    const k = evt.key.toLowerCase();
    if (evt.ctrlKey || evt.metaKey) {
      if (k === "z" && !evt.shiftKey) undo();
      else if (k === "y" || (k === "z" && evt.shiftKey)) redo();
      else if (k === "s") save();
      else return;
      evt.preventDefault();
      return;
    }
    if (evt.altKey) return;
    const b = st.behaviours.findIndex((x) => x.key.toLowerCase() === k);
    if (b >= 0 && (sel.edge || sel.nodes.length === 2)) { behaviourKey(b); evt.preventDefault(); return; }
    const r = view.getBoundingClientRect();
    switch (k) {
      case "v": setMode("select"); break;
      case "c": setMode("changepoint"); break;
      case "d": setMode("destination"); break;
      case "j": if (mode === "junction" && junction) placeJunction(); else setMode("junction"); break;
      case "a": case "enter": acceptSuggestion(); break;
      case "k": toggleKind(); break;
      case "b": edit([{ op: "bidirectional" }]); break;
      case "delete": case "backspace": deleteSelection(); break;
      case "escape": sel = { nodes: [], edge: null }; junction = null; refreshPanel(); break;
      case "+": case "=": zoomAt(r.width / 2, r.height / 2, 1.25); break;
      case "-": case "_": zoomAt(r.width / 2, r.height / 2, 0.8); break;
      case "0": fit(); break;
      default:
        if (b >= 0) behaviourKey(b);
        else return;
    }
    evt.preventDefault();
  });

  for (const b of document.querySelectorAll("#modes button")) b.onclick = () => setMode(b.dataset.mode);
  $("undo").onclick = undo;
  $("redo").onclick = redo;
  $("save").onclick = save;
  $("fit").onclick = () => fit();
  $("armdist").addEventListener("change", () => { $("armdist").dataset.user = "1"; drawLayers(); });

  // For scripts and the browser test: the state, and map pixel -> client coordinates.
  window.samEditor = { ready, state: () => st, toScreen, idle: () => busy };

  queue(async () => {
    setState(await api("GET", "/api/state"));
    setMode("select");
    readyResolve();
  });
})();
