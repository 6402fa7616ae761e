// srmr view: the page. Every change goes through srmr's JSON API; the page
// draws what the server answers (the world as srmr draws it, as SVG).
"use strict";
const $ = (id) => document.getElementById(id);
let state = null;
let selected = null;
let timer = null;

async function api(method, path, body) {
  const options = { method, headers: { "Content-Type": "application/json" } };
  if (body !== undefined) options.body = JSON.stringify(body);
  const reply = await fetch(path, options);
  const data = await reply.json();
  if (!reply.ok) throw new Error(data.error || reply.statusText);
  return data;
}

// Runs one page action, shows its error (if any) and how long it took.
async function act(name, work) {
  const start = performance.now();
  try {
    await work();
    $("message").textContent = "";
  } catch (e) {
    $("message").textContent = e.message;
    stop();
  }
  const ms = performance.now() - start;
  $("timing").textContent = `${name}: ${ms.toFixed(1)} ms`;
  $("timing").dataset.ms = ms.toFixed(2);
}

function show(s) {
  state = s;
  $("world").innerHTML = s.svg || "";
  const reward = Number(s.reward).toFixed(3);
  $("status").textContent =
    `t = ${s.t} / ${s.steps}, turn ${s.turn} of ${s.modules}, next module ${s.current ?? "–"}, ` +
    `reward ${reward}, seed ${s.seed}, ${s.order}, ${s.controller}`;
  $("status").dataset.t = s.t;
  $("positions").textContent = s.cells.map((c, i) => `${i} ${c.join(" ")}`).join("\n");
  $("m-pick").max = s.modules - 1;
  showController(s.controller);
  $("play").disabled = s.over && !timer;
  if (s.over) stop();
  if (selected !== null && selected < s.modules) inspect({ index: selected });
  else clearInspector();
}

// The controller menu names what runs: hand, random, or a file or trial.
function showController(name) {
  const menu = $("controller");
  if ([...menu.options].some((o) => o.value === name)) { menu.value = name; return; }
  let option = [...menu.options].find((o) => o.value === "file");
  if (!option) { option = new Option("", "file"); menu.add(option); }
  option.textContent = name;
  menu.value = "file";
}

function clearInspector() {
  selected = null;
  $("m-index").textContent = "–";
  $("m-body").hidden = true;
  $("m-hint").hidden = false;
}

// The 3x3 neighbourhood: bit k-1 for position k (1 N, 2 NE, 4 E, 8 SE, 16 S, 32 SW, 64 W, 128 NW).
const LAYOUT = [[128, 1, 2], [64, 0, 4], [32, 16, 8]];

// 3D: the 27 cells around a module in bit order (x fastest), drawn as the
// layers z+1, z, z-1, each with +y at the top.
const CLASS_3D = { self: "self", seen: "module", module: "unseen", solid: "solid", empty: "" };

function layers3d(m) {
  const box = document.createElement("div");
  box.className = "layers";
  for (const dz of [1, 0, -1]) {
    const fig = document.createElement("figure");
    const grid = document.createElement("div");
    grid.className = "obs";
    for (const dy of [1, 0, -1]) {
      for (const dx of [-1, 0, 1]) {
        const d = document.createElement("div");
        const kind = m.around[(dz + 1) * 9 + (dy + 1) * 3 + (dx + 1)];
        d.className = CLASS_3D[kind];
        d.title = kind;
        if (kind === "self") d.textContent = m.module;
        grid.appendChild(d);
      }
    }
    fig.appendChild(grid);
    fig.insertAdjacentHTML("beforeend", `<figcaption>z${dz > 0 ? "+1" : dz < 0 ? "−1" : ""}</figcaption>`);
    box.appendChild(fig);
  }
  return box;
}

async function inspect(where) {
  const query = where.index !== undefined ? `index=${where.index}` : `x=${where.x}&y=${where.y}`;
  const m = await api("GET", `/api/module?${query}`);
  selected = m.module;
  $("m-index").textContent = m.module;
  $("m-hint").hidden = true;
  $("m-body").hidden = false;
  $("m-cell").textContent = `(${m.cell.join(", ")})`;
  $("m-next").textContent = m.next ? ", next to move" : "";
  const obs = $("m-obs");
  obs.innerHTML = "";
  obs.className = m.around ? "" : "obs";
  if (m.around) obs.appendChild(layers3d(m));
  else {
    for (const row of LAYOUT) {
      for (const bit of row) {
        const d = document.createElement("div");
        if (bit === 0) { d.className = "self"; d.textContent = m.module; }
        else if (m.observation & bit) d.className = "module";
        else if (m.solid & bit) d.className = "solid";
        obs.appendChild(d);
      }
    }
  }
  $("m-exec").textContent = m.executable.join(" ") || "none";
  $("m-pre").textContent = m.prescreened.join(" ") || "none";
  const choice = $("m-choice");
  choice.innerHTML = "";
  if (m.chooses.probabilities) {
    const p = m.chooses.probabilities;
    choice.innerHTML = "<p>the policy's probabilities:</p>";
    m.actions.forEach((a, k) => {
      const bar = document.createElement("div");
      bar.className = "bar";
      bar.innerHTML = `<span>${a.padEnd(5)}</span><span class="fill" style="width:${(p[k] * 8).toFixed(2)}em"></span><span>${p[k].toFixed(3)}</span>`;
      choice.appendChild(bar);
    });
  } else if (m.chooses.action) {
    const r = m.chooses.rule;
    choice.innerHTML = r
      ? `<p>the rules choose <b>${m.chooses.action}</b>: the rule at line ${r.line}${r.comment ? " (" + r.comment + ")" : ""}</p>`
      : "<p>no rule matches: <b>NOP</b></p>";
  }
}

function stop() {
  if (timer) clearTimeout(timer);
  timer = null;
  $("play").textContent = "Play";
}

// Playing while `timer` is set; the next step is asked for only once the
// last one is drawn, so slow answers never pile up.
async function tick() {
  await act("step", async () => show(await api("POST", "/api/step", { steps: 1 })));
  if (timer !== null && state && !state.over) timer = setTimeout(tick, 1000 / Number($("speed").value));
  else stop();
}

function play() {
  $("play").textContent = "Pause";
  timer = setTimeout(tick, 0);
}

$("play").onclick = () => {
  if (timer) stop();
  else play();
};
$("turn").onclick = () => act("turn", async () => show(await api("POST", "/api/step", { turns: 1 })));
$("step").onclick = () => act("step", async () => show(await api("POST", "/api/step", { steps: 1 })));
$("speed").oninput = () => { $("speed-value").textContent = $("speed").value; };
$("reset").onclick = () => act("reset", async () => {
  stop();
  show(await api("POST", "/api/reset", {
    seed: Number($("seed").value), order: $("order").value, steps: Number($("steps").value),
  }));
});
$("controller").onchange = () => act("controller", async () => {
  stop();
  show(await api("POST", "/api/controller", { kind: $("controller").value }));
});
$("upload").onchange = () => act("load", async () => {
  const file = $("upload").files[0];
  if (!file) return;
  const text = await file.text();
  const kind = file.name.endsWith(".json") ? "policy" : "rules";
  stop();
  show(await api("POST", "/api/controller", { kind, text, name: file.name }));
});

$("m-go").onclick = () => act("inspect", async () => inspect({ index: Number($("m-pick").value) }));

$("world").onclick = (event) => {
  const svg = $("world").querySelector("svg");
  if (!svg || !state || !state.grid || !state.grid.cell) return;
  const box = svg.getBoundingClientRect();
  const g = state.grid;
  const x = g.x_min + Math.floor((event.clientX - box.left - g.left) / g.cell);
  const y = g.y_max - Math.floor((event.clientY - box.top - g.top) / g.cell);
  const mode = document.querySelector("input[name=mode]:checked").value;
  if (mode === "inspect") {
    act("inspect", async () => {
      if (state.cells.some((c) => c[0] === x && c[1] === y)) await inspect({ x, y });
      else clearInspector();
    });
  } else {
    act("edit", async () => { stop(); show(await api("POST", "/api/edit", { x, y, what: mode })); });
  }
};

// The learning view: a trial on this robot, its curve, and (when followed)
// its latest policy run greedily from t = 0 each time one comes.
let lastSnapshot = null;

function drawCurve(t) {
  const svg = $("curve");
  if (!t.curve.length) { svg.hidden = true; return; }
  svg.hidden = false;
  const [w, h, pad] = [420, 150, 28];
  const ys = t.curve.map((p) => p[1]);
  const lo = Math.min(0, ...ys), hi = Math.max(1e-9, ...ys);
  const x = (e) => pad + (w - 2 * pad) * e / Math.max(1, t.episodes);
  const y = (r) => h - pad + (2 * pad - h) * (r - lo) / (hi - lo);
  const points = t.curve.map((p) => `${x(p[0]).toFixed(1)},${y(p[1]).toFixed(1)}`).join(" ");
  svg.innerHTML = `<polyline points="${points}"/>` +
    `<text x="${pad}" y="${h - 8}">0</text><text x="${w - pad}" y="${h - 8}" text-anchor="end">${t.episodes} episodes</text>` +
    `<text x="4" y="${pad - 8}">reward ${hi.toFixed(2)}</text><text x="4" y="${h - pad}">${lo.toFixed(2)}</text>`;
}

async function pollTrain() {
  const t = await api("GET", "/api/train");
  $("train-status").textContent = `${t.done} / ${t.episodes} episodes` + (t.running ? "" : " (done)");
  drawCurve(t);
  if ($("follow").checked && t.snapshot !== null && t.snapshot !== lastSnapshot) {
    lastSnapshot = t.snapshot;
    show(await api("POST", "/api/controller", { kind: "learned" }));
    if (!timer) play();
  }
  if (t.running) setTimeout(() => act("learning", pollTrain), 500);
}

$("learn").onclick = () => act("learn", async () => {
  await api("POST", "/api/train", {
    episodes: Number($("episodes").value), learner: $("learner").value, mode: $("mode").value,
  });
  lastSnapshot = null;
  await pollTrain();
});

// A robot of cubes: drawn in isometric view, inspected by number, run by a
// 3D policy or at random, with shuffled turns; not edited, not learned on.
function cubesOnly(s) {
  document.title = "srmr view (3D)";
  $("world").title = "the robot in isometric view: give a module's number to inspect it";
  $("world").style.cursor = "default";
  $("editing").hidden = true;
  $("editing").insertAdjacentHTML("afterend", `<span class="hint" title="${s.not_editable}">3D: edited in its shape file</span>`);
  $("controller").querySelector("option[value=hand]").remove();
  $("order").disabled = true;
  $("shape").download = "robot.cubes";
  for (const id of ["episodes", "learner", "mode", "learn", "follow"]) $(id).disabled = true;
  $("no-learning").hidden = false;
  $("no-learning").textContent = s.not_learning;
}

act("load", async () => {
  const s = await api("GET", "/api/state");
  if (s.dimensions === 3) cubesOnly(s);
  $("seed").value = s.seed;
  $("order").value = s.order;
  $("steps").value = s.steps;
  show(s);
});
