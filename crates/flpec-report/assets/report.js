// flpec report: builds the page from the JSON in #flpec-data with uPlot (inlined before).
// No network: everything the page needs is in this file. window.flpecReport is the handle
// the browser tests (and a curious user at the console) drive the page by.
"use strict";
(function () {
  const DATA = JSON.parse(document.getElementById("flpec-data").textContent);
  const main = document.getElementById("main");
  const banner = document.getElementById("banner");
  const api = { data: DATA, plots: [], zoom: null, fullRange: null };
  window.flpecReport = api;

  // ---------------------------------------------------------------- small helpers
  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v == null) continue;
      if (k === "class") e.className = v;
      else if (k === "text") e.textContent = v;
      else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
      else e.setAttribute(k, v);
    }
    for (const c of children) if (c != null) e.append(c);
    return e;
  }
  /** A number as shown: 6 significant digits, exponent form outside [1e-3, 1e6). */
  function fmt(x) {
    if (x === null || x === undefined) return "\u2013";
    if (typeof x === "boolean") return x ? "true" : "false";
    if (typeof x !== "number") return String(x);
    if (!isFinite(x)) return String(x);
    if (x === 0) return "0";
    const a = Math.abs(x);
    if (Number.isInteger(x) && a < 1e9) return String(x);
    if (a >= 1e6 || a < 1e-3) return x.toExponential(5).replace(/\.?0+e/, "e");
    return String(Number(x.toPrecision(6)));
  }
  /** Axis tick labels: as fmt, but exponent form from 1e5 up (pressures read as 2e6, not 2000000). */
  function tickValues(u, vals) {
    return vals.map((x) => (x != null && x !== 0 && Math.abs(x) >= 1e5 ? x.toExponential(3).replace(/\.?0+e/, "e").replace("e+", "e") : fmt(x)));
  }
  function b64bytes(b64) {
    const s = atob(b64);
    const bytes = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
    return bytes;
  }
  /** One packed column (Rust's table::pack): base64, zlib (the browser's own inflater), unshuffle. */
  async function inflate(b64, width) {
    const stream = new Blob([b64bytes(b64)]).stream().pipeThrough(new DecompressionStream("deflate"));
    const shuffled = new Uint8Array(await new Response(stream).arrayBuffer());
    const n = shuffled.length / width;
    const bytes = new Uint8Array(shuffled.length);
    for (let j = 0; j < width; j++) {
      const base = j * n;
      for (let i = 0; i < n; i++) bytes[i * width + j] = shuffled[base + i];
    }
    return bytes.buffer;
  }
  /** Packed columns (Rust's pack_columns) -> {names, t, cols: {name: Float32Array}}. */
  async function unpack(p) {
    if (!p || !p.rows) return null;
    const t = new Float64Array(await inflate(p.t_s, 8));
    const cols = {};
    const arrays = await Promise.all(p.columns.map((c) => inflate(c, 4)));
    p.names.slice(1).forEach((n, i) => { cols[n] = new Float32Array(arrays[i]); });
    return { names: p.names.slice(1), t, cols };
  }
  function lowerBound(t, x) {
    let lo = 0, hi = t.length;
    while (lo < hi) { const m = (lo + hi) >> 1; if (t[m] < x) lo = m + 1; else hi = m; }
    return lo;
  }
  const num = (v) => (v == null || Number.isNaN(v) ? null : v);
  /**
   * The samples of `names` over [t0, t1] for `buckets` pixels: every sample when there are
   * few enough, else per bucket its first and last instant carrying the series' minimum and
   * maximum in the order they occur (the extremes survive, the line is not aliased).
   */
  function decimate(tr, names, t0, t1, buckets) {
    const t = tr.t;
    const i0 = Math.max(0, lowerBound(t, t0) - 1);
    const i1 = Math.min(t.length, lowerBound(t, t1) + 1);
    const out = [[]].concat(names.map(() => []));
    const n = i1 - i0;
    if (n <= 2 * buckets) {
      for (let i = i0; i < i1; i++) {
        out[0].push(t[i]);
        names.forEach((c, k) => out[k + 1].push(num(tr.cols[c][i])));
      }
      return out;
    }
    const per = n / buckets;
    for (let b = 0; b < buckets; b++) {
      const lo = i0 + Math.floor(b * per), hi = Math.min(i1, i0 + Math.floor((b + 1) * per));
      if (hi <= lo) continue;
      out[0].push(t[lo], t[hi - 1]);
      names.forEach((c, k) => {
        const v = tr.cols[c];
        let mn = Infinity, mx = -Infinity, imn = -1, imx = -1;
        for (let i = lo; i < hi; i++) {
          const x = v[i];
          if (x < mn) { mn = x; imn = i; }
          if (x > mx) { mx = x; imx = i; }
        }
        if (imn < 0) { out[k + 1].push(null, null); return; }
        if (imn <= imx) out[k + 1].push(mn, mx); else out[k + 1].push(mx, mn);
      });
    }
    return out;
  }
  function get(obj, path) {
    return path.split("/").reduce((o, k) => (o == null ? undefined : o[k]), obj);
  }
  const COLORS = ["#1f5fbf", "#d1495b", "#2a9d4b", "#e08a00", "#7a3d9a", "#00a0b0", "#8c564b", "#555555"];

  /** A table whose headers sort it (numbers numerically, text alphabetically). */
  function sortableTable(columns, rows, opts) {
    opts = opts || {};
    const thead = el("thead", {}, el("tr", {}, ...columns.map((c) => el("th", { text: c.label, title: c.title || c.label }))));
    const tbody = el("tbody");
    const table = el("table", { class: "sortable", id: opts.id }, thead, tbody);
    let order = rows.map((_, i) => i);
    let filter = () => true;
    function fill() {
      tbody.replaceChildren();
      for (const i of order) {
        if (!filter(rows[i])) continue;
        const tr = el("tr", { class: opts.onRow ? "clickable" : null, "data-row": i });
        columns.forEach((c) => {
          const v = c.value(rows[i]);
          const td = el("td", { class: c.cls, title: typeof v === "number" ? String(v) : null });
          if (c.render) td.append(c.render(rows[i])); else td.textContent = fmt(v);
          tr.append(td);
        });
        if (opts.onRow) tr.addEventListener("click", () => {
          tbody.querySelectorAll("tr.selected").forEach((r) => r.classList.remove("selected"));
          tr.classList.add("selected");
          opts.onRow(rows[i], i);
        });
        tbody.append(tr);
      }
    }
    thead.querySelectorAll("th").forEach((th, k) => th.addEventListener("click", () => {
      const dir = th.dataset.sort === "asc" ? "desc" : "asc";
      thead.querySelectorAll("th").forEach((h) => delete h.dataset.sort);
      th.dataset.sort = dir;
      const key = (i) => columns[k].value(rows[i]);
      order.sort((a, b) => {
        const x = key(a), y = key(b);
        const xn = typeof x === "number", yn = typeof y === "number";
        let r;
        if (x == null && y == null) r = 0; else if (x == null) r = 1; else if (y == null) r = -1;
        else if (xn && yn) r = x - y; else r = String(x).localeCompare(String(y));
        return dir === "asc" ? r : -r;
      });
      fill();
    }));
    fill();
    table.setFilter = (f) => { filter = f; fill(); };
    return table;
  }
  /** Key/value rows of an object's numbers (and short texts), for one or two runs. */
  function kvTable(title, objs, path, labels) {
    const first = objs.find((o) => o && typeof o === "object") || {};
    const keys = Object.keys(first).filter((k) => first[k] === null || typeof first[k] !== "object");
    if (!keys.length) return null;
    const head = labels.length > 1 ? el("thead", {}, el("tr", {}, el("th", { text: "" }), ...labels.map((l) => el("th", { text: l })), el("th", { text: "B \u2212 A" }))) : null;
    const body = el("tbody");
    for (const k of keys) {
      const tr = el("tr", {}, el("td", { text: k }));
      objs.forEach((o, r) => {
        const v = o ? o[k] : undefined;
        tr.append(el("td", { class: "num" + (r ? " b" : ""), "data-path": path ? (path + "/" + k) : k, "data-run": r, title: v == null ? null : String(v), text: fmt(v) }));
      });
      if (objs.length > 1) {
        const a = objs[0] && objs[0][k], b = objs[1] && objs[1][k];
        tr.append(el("td", { class: "num", text: typeof a === "number" && typeof b === "number" ? fmt(b - a) : "" }));
      }
      body.append(tr);
    }
    return el("div", { class: "card" }, el("h3", { text: title }), el("table", { class: "kv" }, head, body));
  }
  /** `section.key` -> value text of the TOML `flpec check` prints (one `key = value` a line). */
  function tomlKeys(text) {
    const out = new Map();
    let section = "";
    for (const raw of text.split("\n")) {
      const line = raw.trim();
      if (!line || line.startsWith("#")) continue;
      const h = line.match(/^\[+([^\]]+)\]+$/);
      if (h) { section = h[1].trim(); continue; }
      const kv = line.match(/^([^=]+?)\s*=\s*(.*)$/);
      if (kv) out.set((section ? section + "." : "") + kv[1].trim(), kv[2]);
    }
    return out;
  }
  function problemsBanner(problems) {
    if (!problems.length) return;
    banner.append(el("div", { class: "banner-bad", id: "incomplete" },
      "Incomplete: this report shows what was written.",
      el("ul", {}, ...problems.map((p) => el("li", { text: p })))));
  }
  function plotWidth() { return Math.max(480, main.clientWidth - 8); }

  // ---------------------------------------------------------------- run report
  /** Trace groups, in the order shown; a column goes to the first group that claims it. */
  const GROUPS = [
    { id: "pressures", title: "Pressures", match: (n) => /^p[cep](_sensor)?_pa$/.test(n) },
    { id: "piston", title: "Piston and valves", match: (n) => /^(xv_m|xev_m|ve_m3)$/.test(n) },
    { id: "flows", title: "Mass flows", match: (n) => /^mdot_(inj|\d)/.test(n) },
    { id: "commands", title: "Commands (0/1)", match: (n) => /^(injector_open|exhaust_open|spark)$/.test(n) },
    { id: "reservoir", title: "Reservoir and load", match: (n) => /^(p_reservoir|mdot_load|mdot_demand)/.test(n) },
    { id: "temperatures", title: "Temperatures", match: (n) => /_k$/.test(n) },
    { id: "heat", title: "Heat release", match: (n) => /^(q_j|qdot_w|heat_released_j)$/.test(n) },
    { id: "other", title: "Other", match: () => true },
  ];
  const UNITS = [["_kg_per_s", "kg/s"], ["_m3_per_s", "m\u00b3/s"], ["_pa", "Pa"], ["_k", "K"], ["_m3", "m\u00b3"], ["_m", "m"], ["_j", "J"], ["_w", "W"]];
  function unitOf(name) {
    for (const [s, u] of UNITS) if (name.endsWith(s)) return u;
    return "0/1";
  }

  async function runReport() {
    const runs = DATA.runs;
    const labels = runs.length > 1 ? ["A", "B"] : [""];
    const traces = await Promise.all(runs.map((r) => unpack(r.trace)));
    const problems = [];
    runs.forEach((r, i) => r.problems.forEach((p) => problems.push((runs.length > 1 ? labels[i] + " (" + r.dir + "): " : "") + p)));
    problemsBanner(problems);
    const summaries = runs.map((r) => r.summary || {});
    const s0 = summaries[0];

    // Headline: the numbers a reader looks for first (each also in its table below).
    const HEADLINE = [
      ["performance/spark_rate_hz", "spark rate [Hz]"], ["pumped_mass_kg", "pumped mass [kg]"],
      ["performance/isothermal_efficiency", "isothermal efficiency"], ["supply/fraction_in_band", "time in band"],
      ["supply/unmet_kg", "unmet demand [kg]"], ["mass_balance/relative", "mass residual (relative)"],
      ["energy_balance/relative", "first-law residual (relative)"], ["t_reached_s", "reached [s]"],
    ];
    const strip = el("div", { class: "headline", id: "headline" });
    for (const [path, label] of HEADLINE) {
      const vals = summaries.map((s) => get(s, path));
      if (vals.every((v) => v === undefined || v === null)) continue;
      strip.append(el("div", { class: "stat" }, el("div", { class: "label", text: label }),
        ...vals.map((v, r) => el("div", { class: "value num", "data-path": path, "data-run": r, title: v == null ? null : String(v), text: (labels[r] ? labels[r] + " " : "") + fmt(v) }))));
    }
    main.append(strip);

    // Provenance.
    const prov = el("div", { class: "cards" });
    runs.forEach((r, i) => {
      const s = summaries[i];
      const card = el("div", { class: "card" }, el("h3", { text: (labels[i] ? labels[i] + ": " : "") + (s.scenario || (r.scenario && r.scenario.argument) || "(unnamed)") }));
      card.append(el("div", {}, "Folder: ", el("code", { text: r.dir })));
      if (s.kind) card.append(el("div", { text: "Kind: " + s.kind }));
      if (r.scenario) {
        card.append(el("div", {}, "Scenario: ", el("code", { text: r.scenario.argument || "(file)" })));
        card.append(el("div", { text: "Overrides: " + (r.scenario.sets.length ? "" : "none") }));
        if (r.scenario.sets.length) card.append(el("ul", {}, ...r.scenario.sets.map((x) => el("li", {}, el("code", { text: "--set " + x })))));
        card.append(el("details", {}, el("summary", { text: "Resolved scenario (TOML)" }), el("pre", { text: r.scenario.toml })));
      } else {
        card.append(el("div", { class: "note", text: "The scenario and its overrides are not recorded in this folder (flpec run --report records them in scenario.toml)." }));
      }
      prov.append(card);
    });
    main.append(el("h2", { text: "Scenario" }), prov);
    if (runs.length > 1 && runs.every((r) => r.scenario)) {
      // What differs between the two resolved scenarios, key by key.
      const a = tomlKeys(runs[0].scenario.toml), b = tomlKeys(runs[1].scenario.toml);
      const keys = [...new Set([...a.keys(), ...b.keys()])].filter((k) => a.get(k) !== b.get(k));
      main.append(el("h3", { text: "Where the scenarios differ" }), keys.length
        ? el("table", { class: "kv", id: "scenario-diff" }, el("thead", {}, el("tr", {}, el("th", { text: "key" }), el("th", { text: "A" }), el("th", { text: "B" }))),
          el("tbody", {}, ...keys.map((k) => el("tr", {}, el("td", {}, el("code", { text: k })), el("td", { class: "num", text: a.has(k) ? a.get(k) : "(absent)" }), el("td", { class: "num b", text: b.has(k) ? b.get(k) : "(absent)" })))))
        : el("div", { class: "note", id: "scenario-diff", text: "The resolved scenarios are the same." }));
    }

    // Warnings.
    const warnings = [];
    summaries.forEach((s, i) => (s.warnings || []).forEach((w) => warnings.push((labels[i] ? labels[i] + ": " : "") + w)));
    main.append(el("h2", { text: "Warnings" }), warnings.length
      ? el("div", { class: "warnings", id: "warnings" }, el("ul", {}, ...warnings.map((w) => el("li", { text: w }))))
      : el("div", { class: "note", id: "warnings", text: "None." }));

    // Headline numbers and balances.
    const nums = el("div", { class: "cards", id: "numbers" });
    const add = (c) => c && nums.append(c);
    add(kvTable("Run", summaries, "", labels));
    add(kvTable("Performance", summaries.map((s) => s.performance), "performance", labels));
    add(kvTable("Air supply", summaries.map((s) => s.supply), "supply", labels));
    add(kvTable("Mass balance [kg]", summaries.map((s) => s.mass_balance), "mass_balance", labels));
    add(kvTable("Energy balance [J]", summaries.map((s) => s.energy_balance), "energy_balance", labels));
    add(kvTable("Solver", summaries.map((s) => s.solver), "solver", labels));
    main.append(el("h2", { text: "Summary" }), nums.childElementCount ? nums
      : el("div", { class: "note", text: "No summary: summary.json is missing or unreadable (see the banner at the top)." }));

    if (traces.some((t) => t)) timePlots(runs, traces, summaries, labels);
    cycleTable(summaries[0], runs.length > 1 ? summaries[1] : null);
    energyPlot(s0);
  }

  function markerTimes(run, names) {
    const ev = run.events;
    const out = {};
    names.forEach((n) => (out[n] = []));
    if (!ev) return out;
    ev.event.forEach((e, i) => { if (out[e]) out[e].push(ev.t_s[i]); });
    return out;
  }

  function timePlots(runs, traces, summaries, labels) {
    const present = traces[0] || traces[1];
    const allNames = [];
    traces.forEach((t) => t && t.names.forEach((n) => { if (!allNames.includes(n)) allNames.push(n); }));
    const groups = GROUPS.map((g) => ({ ...g, cols: [] }));
    for (const n of allNames) groups.find((g) => g.match(n)).cols.push(n);
    // At most two units per plot (left and right axes); a third goes to "Other".
    const other = groups[groups.length - 1];
    for (const g of groups.slice(0, -1)) {
      const units = [...new Set(g.cols.map(unitOf))];
      if (units.length > 2) {
        const extra = g.cols.filter((c) => units.indexOf(unitOf(c)) >= 2);
        g.cols = g.cols.filter((c) => !extra.includes(c));
        other.cols.push(...extra);
      }
    }
    const shown = groups.filter((g) => g.cols.length);
    let T0 = Infinity, T1 = -Infinity;
    traces.forEach((t) => { if (t && t.t.length) { T0 = Math.min(T0, t.t[0]); T1 = Math.max(T1, t.t[t.t.length - 1]); } });
    const marks = runs.map((r) => markerTimes(r, ["spark", "cycle_completed", "pumping_started", "end_of_pumping", "stroke_peak"]));
    const interval = present.t.length > 1 ? (present.t[present.t.length - 1] - present.t[0]) / (present.t.length - 1) : 0;

    main.append(el("h2", { text: "Traces" }),
      el("div", { class: "legend-note" },
        el("span", { text: "Drag to zoom, double-click for the whole run; every plot follows." }),
        el("span", { text: "Red lines: sparks; grey lines: cycle completed." }),
        el("span", { text: "Samples: " + present.t.length + " at " + fmt(interval) + " s; zoomed in far enough, every written sample is drawn." }),
        runs.length > 1 ? el("span", { text: "A solid, B dashed." }) : null));
    const plots = [];
    let syncing = false;
    let range = [T0, T1];

    function dataFor(g, t0, t1, width) {
      const tables = [];
      traces.forEach((tr, r) => {
        if (!tr) return;
        const cols = g.cols.filter((c) => tr.cols[c]);
        tables.push({ r, cols, d: decimate(tr, cols, t0, t1, Math.max(50, Math.floor(width))) });
      });
      if (tables.length === 1) return { data: tables[0].d, order: tables[0].cols.map((c) => [tables[0].r, c]) };
      const joined = uPlot.join(tables.map((t) => t.d));
      const order = [];
      tables.forEach((t) => t.cols.forEach((c) => order.push([t.r, c])));
      return { data: joined, order };
    }

    function drawMarkers(u, g) {
      const ctx = u.ctx, { left, top, width, height } = u.bbox;
      const [x0, x1] = [u.scales.x.min, u.scales.x.max];
      ctx.save();
      ctx.beginPath(); ctx.rect(left, top, width, height); ctx.clip();
      marks.forEach((m, r) => {
        ctx.setLineDash(r ? [5, 4] : []);
        const lines = [["spark", "rgba(209,73,91,0.55)"], ["cycle_completed", "rgba(90,90,90,0.35)"]];
        for (const [name, color] of lines) {
          ctx.strokeStyle = color; ctx.lineWidth = 1;
          for (const t of m[name]) {
            if (t < x0 || t > x1) continue;
            const x = Math.round(u.valToPos(t, "x", true)) + 0.5;
            ctx.beginPath(); ctx.moveTo(x, top); ctx.lineTo(x, top + height); ctx.stroke();
          }
        }
      });
      ctx.setLineDash([]);
      if (g.id === "pressures") {
        // The controller's detections, on P_p at the instant detected.
        const symbols = [["pumping_started", "#2a9d4b", "up"], ["end_of_pumping", "#e08a00", "down"], ["spark", "#d1495b", "diamond"], ["stroke_peak", "#7a3d9a", "square"]];
        marks.forEach((m, r) => {
          const tr = traces[r];
          if (!tr || !tr.cols.pp_pa) return;
          for (const [name, color, shape] of symbols) {
            ctx.fillStyle = color;
            for (const t of m[name]) {
              if (t < x0 || t > x1) continue;
              const i = Math.min(tr.t.length - 1, lowerBound(tr.t, t));
              const v = tr.cols.pp_pa[i];
              if (!isFinite(v)) continue;
              const x = u.valToPos(t, "x", true), y = u.valToPos(v, "y", true);
              const s = 5 * (window.devicePixelRatio || 1);
              ctx.beginPath();
              if (shape === "up") { ctx.moveTo(x, y - s); ctx.lineTo(x + s, y + s); ctx.lineTo(x - s, y + s); }
              else if (shape === "down") { ctx.moveTo(x, y + s); ctx.lineTo(x + s, y - s); ctx.lineTo(x - s, y - s); }
              else if (shape === "diamond") { ctx.moveTo(x, y - s); ctx.lineTo(x + s, y); ctx.lineTo(x, y + s); ctx.lineTo(x - s, y); }
              else ctx.rect(x - s * 0.7, y - s * 0.7, s * 1.4, s * 1.4);
              ctx.closePath(); ctx.fill();
            }
          }
        });
      }
      ctx.restore();
    }

    function zoomAll(t0, t1) {
      if (!(t1 > t0)) return;
      syncing = true;
      range = [t0, t1];
      try {
        for (const p of plots) {
          const { data } = dataFor(p.group, t0, t1, p.u.bbox.width / (window.devicePixelRatio || 1));
          p.u.setData(data, false);
          p.u.setScale("x", { min: t0, max: t1 });
        }
      } finally { syncing = false; }
    }

    for (const g of shown) {
      const units = [...new Set(g.cols.map(unitOf))];
      const { data, order } = dataFor(g, T0, T1, plotWidth());
      const series = [{ label: "t [s]", value: (u, v) => (v == null ? "" : v.toFixed(6)) }];
      order.forEach(([r, c]) => {
        const k = g.cols.indexOf(c);
        series.push({
          label: c + (runs.length > 1 ? " (" + labels[r] + ")" : ""),
          stroke: COLORS[k % COLORS.length],
          width: 1.25,
          dash: r ? [6, 4] : undefined,
          scale: units.indexOf(unitOf(c)) === 1 ? "y2" : "y",
          spanGaps: true,
          points: { show: false },
          value: (u, v) => fmt(v),
        });
      });
      // Every plot has a right axis of the same width (empty when the group has one unit), so
      // that one instant stands at the same pixel column in every plot.
      const axes = [
        { label: "t [s]", size: 40 },
        { label: units[0] ? "[" + units[0] + "]" : "", scale: "y", size: 70, values: tickValues },
        units[1]
          ? { label: "[" + units[1] + "]", scale: "y2", side: 1, size: 70, grid: { show: false }, values: tickValues }
          : { label: " ", scale: "y", side: 1, size: 70, grid: { show: false }, ticks: { show: false }, values: () => [] },
      ];
      const scales = { x: { time: false } };
      if (units[1]) scales.y2 = { auto: true };
      const holder = el("div", { class: "plot", id: "plot-" + g.id });
      if (g.id === "pressures") {
        main.append(el("div", { class: "legend-note" },
          el("span", { style: "color:#2a9d4b", text: "\u25B2 pumping start" }),
          el("span", { style: "color:#e08a00", text: "\u25BC end of pumping (P_e sampled)" }),
          el("span", { style: "color:#d1495b", text: "\u25C6 spark" }),
          el("span", { style: "color:#7a3d9a", text: "\u25A0 stroke peak" }),
          el("span", { text: "(the controller's detections, on P_p)" })));
      }
      main.append(holder);
      const opts = {
        title: g.title,
        width: plotWidth(),
        height: 230,
        series,
        axes,
        scales,
        cursor: {
          sync: { key: "flpec-time", setSeries: false },
          drag: { x: true, y: false, setScale: true },
          bind: { dblclick: () => () => { zoomAll(T0, T1); return null; } },
        },
        hooks: {
          draw: [(u) => drawMarkers(u, g)],
          setScale: [(u, key) => {
            if (key !== "x" || syncing) return;
            const { min, max } = u.scales.x;
            if (min === range[0] && max === range[1]) return;
            Promise.resolve().then(() => zoomAll(min, max));
          }],
        },
      };
      const u = new uPlot(opts, data, holder);
      plots.push({ group: g, u });
    }
    api.plots = plots.map((p) => p.u);
    api.plotIds = plots.map((p) => p.group.id);
    api.zoom = zoomAll;
    api.fullRange = [T0, T1];
    api.range = () => range.slice();
    window.addEventListener("resize", () => {
      for (const p of plots) p.u.setSize({ width: plotWidth(), height: 230 });
      zoomAll(range[0], range[1]);
    });
  }

  /** The time span shown for a cycle: from a little before its spark to its end. */
  function cycleSpan(c, next) {
    const t = c.t_spark_s;
    const end = c.t_end_of_stroke_s != null && c.next_injection_s != null ? Math.max(c.next_injection_s, c.t_end_of_stroke_s) : null;
    const period = c.period_s || (next ? next.t_spark_s - t : null) || (end ? end - t : 0.05);
    return [t - 0.1 * period, t + 1.05 * period];
  }

  function cycleTable(s, sB) {
    const cycles = s.cycles;
    if (!cycles || !cycles.length) return;
    // The order summary.json writes them in (the page receives its keys sorted); others after.
    const first = ["index", "t_spark_s", "period_s", "injection_duration_s", "max_pp_pa", "pe_at_pump_end_pa", "pumped", "pumped_mass_kg",
      "next_injection_s", "t_end_of_stroke_s", "recovery", "peak_pc_pa", "misfire", "resparks", "sparks", "energy_window_start_s", "energy_window_end_s",
      "fuel_energy_j", "charge_kg", "heat_released_j", "piston_work_j", "exhaust_enthalpy_out_j", "charge_enthalpy_in_j", "chamber_energy_change_j",
      "impact_losses_j", "damping_losses_j", "pump_work_j", "air_delivered_kg", "air_delivered_enthalpy_j"];
    const keys = Object.keys(cycles[0]).filter((k) => typeof cycles[0][k] !== "object" || cycles[0][k] === null)
      .sort((a, b) => (first.includes(a) ? first.indexOf(a) : first.length) - (first.includes(b) ? first.indexOf(b) : first.length));
    const columns = keys.map((k) => ({ label: k, value: (c) => c[k] }));
    const table = sortableTable(columns, cycles, {
      id: "cycles",
      onRow: (c, i) => {
        if (!api.zoom) return;
        const [t0, t1] = cycleSpan(c, cycles[i + 1]);
        api.zoom(t0, t1);
        document.getElementById("plot-" + api.plotIds[0]).scrollIntoView({ behavior: "instant", block: "start" });
      },
    });
    main.append(el("h2", { text: "Cycles" + (sB ? " (A)" : "") }),
      el("div", { class: "note", text: cycles.length + " cycles. Click a row to show that cycle in the plots; click a header to sort." }),
      el("div", { class: "scroll" }, table));
  }

  function energyPlot(s) {
    const cycles = s.cycles || [];
    if (!s.supply || !cycles.length || cycles[0].fuel_energy_j === undefined) return;
    const terms = ["fuel_energy_j", "heat_released_j", "piston_work_j", "pump_work_j", "air_delivered_enthalpy_j", "exhaust_enthalpy_out_j", "impact_losses_j", "damping_losses_j", "chamber_energy_change_j"]
      .filter((k) => k in cycles[0]);
    const data = [cycles.map((c) => c.index)].concat(terms.map((k) => cycles.map((c) => num(c[k]))));
    const holder = el("div", { class: "plot", id: "plot-energy" });
    main.append(el("h2", { text: "Energy per cycle (finite reservoir)" }),
      el("div", { class: "note", text: "Each cycle's energy window (summary.json cycles[].energy_window_start_s .. end_s): what the fuel brought, where it went." }),
      holder);
    new uPlot({
      title: "Energy per cycle [J]",
      width: plotWidth(), height: 260,
      scales: { x: { time: false } },
      axes: [{ label: "cycle index" }, { label: "[J]", size: 60, values: tickValues }],
      series: [{ label: "cycle" }].concat(terms.map((k, i) => ({
        label: k, stroke: COLORS[i % COLORS.length], width: 1.25,
        points: { show: cycles.length < 60, size: 4 }, value: (u, v) => fmt(v),
      }))),
    }, data, holder);
  }

  // ---------------------------------------------------------------- study report
  function viridis(f) {
    const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
    f = Math.min(1, Math.max(0, f)) * (stops.length - 1);
    const i = Math.min(stops.length - 2, Math.floor(f)), w = f - i;
    const c = stops[i].map((a, k) => Math.round(a + w * (stops[i + 1][k] - a)));
    return "rgb(" + c.join(",") + ")";
  }

  function studyReport() {
    const st = DATA.study;
    problemsBanner(st.problems);
    const meta = st.meta;
    const cols = st.columns;
    const rows = st.rows.map((r) => Object.fromEntries(cols.map((c, i) => [c, r[i]])));
    const numeric = cols.filter((c) => rows.length && rows.every((r) => typeof r[c] === "number" || r[c] === ""));
    const info = el("div", { class: "cards" });
    if (st.kind === "optimize") {
      const p = meta.problem || {};
      info.append(kvTable("Problem", [{ metric: p.metric, sense: p.sense, budget: p.budget, starts: p.starts, seed: p.seed }], "", [""]));
      info.append(kvTable("Result", [{ evaluations: meta.evaluations, best_objective: meta.best && meta.best.objective, best_feasible: meta.best_feasible, improvement: meta.improvement, relative_improvement: meta.relative_improvement }], "", [""]));
      if (meta.best && meta.best.values) {
        const best = {};
        st.inputs.forEach((k, i) => (best[k] = meta.best.values[i]));
        info.append(kvTable("Best values", [best], "", [""]));
      }
    } else {
      const s = meta.study || {};
      info.append(kvTable("Study", [{ scenario: s.scenario, design: meta.design, seed: s.seed, sensitivity: s.sensitivity, wall_time_s: meta.wall_time_s }], "", [""]));
      if (meta.runs) info.append(kvTable("Runs", [meta.runs], "runs", [""]));
      if (s.sets && s.sets.length) info.append(el("div", { class: "card" }, el("h3", { text: "Overrides" }), el("ul", {}, ...s.sets.map((x) => el("li", {}, el("code", { text: "--set " + x }))))));
    }
    const vars = el("table", { class: "kv" }, el("thead", {}, el("tr", {}, ...["key", "lo", "hi", "distribution"].map((h) => el("th", { text: h })))),
      el("tbody", {}, ...((st.kind === "optimize" ? (meta.problem || {}).variables : (meta.study || {}).variables) || []).map((v) =>
        el("tr", {}, el("td", { text: v.key }), el("td", { class: "num", text: fmt(v.lo) }), el("td", { class: "num", text: fmt(v.hi) }), el("td", { text: v.distribution || "" })))));
    info.append(el("div", { class: "card" }, el("h3", { text: "Varied keys" }), vars));
    main.append(el("h2", { text: st.kind === "optimize" ? "Optimisation" : "Study" }), info);

    // Scatter / heat map.
    const metrics = (st.kind === "optimize" ? ["objective", "best_so_far"] : []).concat(st.metrics || []).filter((m) => numeric.includes(m));
    const choices = st.inputs.concat(numeric.filter((c) => !st.inputs.includes(c)));
    const sel = (id, list, v) => { const s = el("select", { id }); list.forEach((c) => s.append(el("option", { value: c, text: c }))); s.value = v; return s; };
    const sx = sel("scatter-x", choices, st.inputs[0] || choices[0]);
    // One varied key: the metric against it (y), coloured by the metric too.
    const sy = sel("scatter-y", choices, st.inputs[1] || (st.inputs.length === 1 && metrics[0]) || choices[1] || choices[0]);
    const sm = sel("scatter-metric", metrics.length ? metrics : numeric, metrics[0] || numeric[0]);
    const canvas = el("canvas", { class: "scatter", id: "scatter", width: 640, height: 440 });
    const readout = el("div", { class: "note", id: "scatter-readout", text: "Hover a point for its row." });
    main.append(el("h2", { text: "Inputs against a metric" }),
      el("div", { class: "controls" }, el("label", {}, "x ", sx), el("label", {}, "y ", sy), el("label", {}, "colour ", sm)),
      el("div", { class: "heat" }, canvas), readout);
    let drawn = [], nearest = 144;
    function drawScatter() {
      const ctx = canvas.getContext("2d");
      const W = canvas.width, H = canvas.height, L = 80, R = 110, T = 16, B = 50;
      ctx.clearRect(0, 0, W, H);
      ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
      const xs = rows.map((r) => r[sx.value]), ys = rows.map((r) => r[sy.value]), ms = rows.map((r) => r[sm.value]);
      const ok = rows.map((_, i) => [xs[i], ys[i]].every((v) => typeof v === "number" && isFinite(v)));
      const pos = (vals) => vals.filter((v, i) => ok[i]);
      const logOf = (v) => v.length && v.every((x) => x > 0) && Math.max(...v) / Math.min(...v) > 30;
      const axis = (vals) => {
        const lg = logOf(vals);
        const f = lg ? Math.log10 : (x) => x;
        let lo = Math.min(...vals.map(f)), hi = Math.max(...vals.map(f));
        if (!(hi > lo)) { lo -= 0.5; hi += 0.5; }
        const pad = (hi - lo) * 0.05;
        return { lg, f, lo: lo - pad, hi: hi + pad };
      };
      const ax = axis(pos(xs)), ay = axis(pos(ys));
      const mv = ms.filter((v) => typeof v === "number" && isFinite(v));
      const mlo = Math.min(...mv), mhi = Math.max(...mv);
      // A full grid over the two inputs is drawn as cells (a heat map) with one equal column
      // per level of x and one row per level of y (so log-spaced levels too), ticks at the
      // levels; anything else as points on continuous axes.
      const ux = [...new Set(pos(xs))].sort((a, b) => a - b), uy = [...new Set(pos(ys))].sort((a, b) => a - b);
      const grid = ux.length * uy.length === ok.filter(Boolean).length && ux.length > 1 && uy.length > 1;
      api.scatterMode = grid ? "heat map" : "points";
      const PW = W - L - R, PH = H - T - B, cw = PW / ux.length, chh = PH / uy.length;
      const px = grid ? (v) => L + (ux.indexOf(v) + 0.5) * cw : (v) => L + (ax.f(v) - ax.lo) / (ax.hi - ax.lo) * PW;
      const py = grid ? (v) => H - B - (uy.indexOf(v) + 0.5) * chh : (v) => H - B - (ay.f(v) - ay.lo) / (ay.hi - ay.lo) * PH;
      drawn = [];
      nearest = grid ? Infinity : 144;
      rows.forEach((r, i) => {
        if (!ok[i]) return;
        const m = ms[i];
        ctx.fillStyle = typeof m === "number" && isFinite(m) ? viridis(mhi > mlo ? (m - mlo) / (mhi - mlo) : 0.5) : "#bbb";
        const x = px(xs[i]), y = py(ys[i]);
        if (grid) {
          ctx.fillRect(Math.floor(x - cw / 2), Math.floor(y - chh / 2), Math.ceil(cw), Math.ceil(chh));
        } else {
          ctx.beginPath(); ctx.arc(x, y, 5, 0, 2 * Math.PI); ctx.fill();
          ctx.strokeStyle = "rgba(0,0,0,0.35)"; ctx.stroke();
        }
        drawn.push([x, y, i]);
      });
      // Axes.
      ctx.strokeStyle = "#333"; ctx.fillStyle = "#222"; ctx.font = "12px sans-serif"; ctx.lineWidth = 1;
      ctx.strokeRect(L, T, PW, PH);
      const ticks = (a, n) => { const out = []; for (let k = 0; k <= n; k++) out.push(a.lo + (a.hi - a.lo) * k / n); return out; };
      ctx.textAlign = "center";
      if (grid) ux.forEach((v) => ctx.fillText(fmt(v), px(v), H - B + 16));
      else ticks(ax, 5).forEach((v) => { const x = L + (v - ax.lo) / (ax.hi - ax.lo) * PW; ctx.fillText(fmt(ax.lg ? 10 ** v : v), x, H - B + 16); });
      ctx.fillText(sx.value + (!grid && ax.lg ? " (log)" : ""), L + PW / 2, H - 12);
      ctx.textAlign = "right";
      if (grid) uy.forEach((v) => ctx.fillText(fmt(v), L - 6, py(v) + 4));
      else ticks(ay, 5).forEach((v) => { const y = H - B - (v - ay.lo) / (ay.hi - ay.lo) * PH; ctx.fillText(fmt(ay.lg ? 10 ** v : v), L - 6, y + 4); });
      ctx.save(); ctx.translate(16, T + PH / 2); ctx.rotate(-Math.PI / 2); ctx.textAlign = "center";
      ctx.fillText(sy.value + (!grid && ay.lg ? " (log)" : ""), 0, 0); ctx.restore();
      // Colour bar.
      const cx = W - R + 24, ch = H - T - B;
      for (let k = 0; k < ch; k++) { ctx.fillStyle = viridis(1 - k / ch); ctx.fillRect(cx, T + k, 16, 1); }
      ctx.strokeStyle = "#333"; ctx.strokeRect(cx, T, 16, ch);
      ctx.fillStyle = "#222"; ctx.textAlign = "left";
      if (mv.length) { ctx.fillText(fmt(mhi), cx + 20, T + 10); ctx.fillText(fmt(mlo), cx + 20, T + ch); }
      ctx.save(); ctx.translate(W - 8, T + ch / 2); ctx.rotate(-Math.PI / 2); ctx.textAlign = "center"; ctx.fillText(sm.value, 0, 0); ctx.restore();
    }
    canvas.addEventListener("mousemove", (e) => {
      const b = canvas.getBoundingClientRect();
      const x = (e.clientX - b.left) * canvas.width / b.width, y = (e.clientY - b.top) * canvas.height / b.height;
      let best = null, bd = nearest;
      for (const [px, py, i] of drawn) { const d = (px - x) ** 2 + (py - y) ** 2; if (d < bd) { bd = d; best = i; } }
      if (best == null) return;
      const r = rows[best];
      readout.textContent = "row " + (r.index ?? best) + ": " + sx.value + " = " + fmt(r[sx.value]) + ", " + sy.value + " = " + fmt(r[sy.value]) + ", " + sm.value + " = " + fmt(r[sm.value]);
    });
    [sx, sy, sm].forEach((s) => s.addEventListener("change", drawScatter));
    drawScatter();
    api.drawScatter = drawScatter;
    api.scatterPoints = () => drawn.length;

    if (st.kind === "optimize" && numeric.includes("best_so_far")) {
      const holder = el("div", { class: "plot", id: "plot-convergence" });
      main.append(el("h2", { text: "Convergence" }), holder);
      const ord = rows.map((_, i) => i);
      api.plots = [new uPlot({
        title: "Objective per evaluation", width: plotWidth(), height: 240, scales: { x: { time: false } },
        axes: [{ label: "evaluation (all starts, in order)" }, { label: (meta.problem || {}).metric || "objective", size: 80, values: tickValues }],
        series: [{ label: "row" }, { label: "objective", stroke: COLORS[0], paths: () => null, points: { show: true, size: 6, fill: COLORS[0] }, value: (u, v) => fmt(v) },
          { label: "best so far", stroke: COLORS[1], width: 1.5, value: (u, v) => fmt(v) }],
      }, [ord, ord.map((i) => num(rows[i].objective)), ord.map((i) => num(rows[i].best_so_far))], holder)];
    }

    // Sobol indices: one row per metric, per varied key the first-order and total index with
    // its 95 % half-width; a metric constant over the design has none.
    if (meta.sensitivity) {
      const entries = Object.entries(meta.sensitivity);
      const keys = (entries[0] && entries[0][1].keys) || [];
      const cell = (v, ci) => {
        if (typeof v !== "number") return el("td", { class: "num note", text: "\u2013" });
        const resolved = typeof ci === "number" && ci < Math.abs(v);
        return el("td", { class: "num" + (resolved ? "" : " unresolved"), title: "\u00b1 " + fmt(ci) + " (95 %)" + (resolved ? "" : ": not resolved by this design") },
          el("span", { class: "bar", style: "width:" + Math.round(50 * Math.min(1, Math.max(0, v))) + "px" }), fmt(v) + " \u00b1 " + fmt(ci));
      };
      const head = el("tr", {}, el("th", { text: "metric" }));
      keys.forEach((k) => head.append(el("th", { text: "S\u2081 " + k }), el("th", { text: "S\u209c " + k })));
      const body = el("tbody");
      for (const [metric, x] of entries) {
        const tr = el("tr", {}, el("td", { text: metric }));
        if (!x.first) tr.append(el("td", { class: "note", colspan: 2 * keys.length, text: "constant over the design: no index" }));
        else keys.forEach((k, i) => tr.append(cell(x.first[i], x.first_ci95 && x.first_ci95[i]), cell(x.total[i], x.total_ci95 && x.total_ci95[i])));
        body.append(tr);
      }
      main.append(el("h2", { text: "Sobol indices" }),
        el("div", { class: "note", text: ((entries[0] || [])[1] || {}).base_points + " base points (Saltelli scheme). S\u2081: first order, S\u209c: total, each \u00b1 its 95 % half-width; greyed where the interval is wider than the index (not resolved by this design)." }),
        el("div", { class: "scroll" }, el("table", { class: "kv", id: "sobol" }, el("thead", {}, head), body)));
    }

    // Design table.
    const columns = cols.map((c) => ({ label: c, value: (r) => (r[c] === "" ? null : r[c]) }));
    const links = st.links || {};
    if (Object.keys(links).length) {
      columns.unshift({ label: "report", value: () => null, render: (r) => (links[String(r.index)] ? el("a", { href: links[String(r.index)], text: "open" }) : "") });
    }
    const table = sortableTable(columns, rows, { id: "design" });
    const filter = el("input", { type: "text", id: "design-filter", placeholder: "filter: status=ok, piston.mass_kg>0.8, or any text" });
    const count = el("span", { class: "note" });
    const applyFilter = () => {
      const parts = filter.value.split(",").map((p) => p.trim()).filter(Boolean);
      const tests = parts.map((p) => {
        const m = p.match(/^([^<>=!]+?)\s*(<=|>=|!=|=|<|>)\s*(.+)$/);
        if (!m || !cols.includes(m[1].trim())) return (r) => Object.values(r).some((v) => String(v).includes(p));
        const [, key, op, raw] = m; const k = key.trim(); const v = Number(raw);
        const cmp = (x) => (isNaN(v) || typeof x !== "number" ? String(x) === raw : x);
        return (r) => {
          const x = r[k];
          switch (op) {
            case "=": return isNaN(v) ? String(x) === raw : x === v;
            case "!=": return isNaN(v) ? String(x) !== raw : x !== v;
            case "<": return cmp(x) < v; case ">": return cmp(x) > v;
            case "<=": return cmp(x) <= v; case ">=": return cmp(x) >= v;
          }
          return true;
        };
      });
      table.setFilter((r) => tests.every((t) => t(r)));
      count.textContent = table.querySelectorAll("tbody tr").length + " of " + rows.length + " rows";
    };
    filter.addEventListener("input", applyFilter);
    main.append(el("h2", { text: "Design (" + st.table_file + ")" }),
      el("div", { class: "controls" }, filter, count),
      Object.keys(links).length ? null : el("div", { class: "note", text: "The runs kept no folders (no runs/<index>/ beside " + st.table_file + "), so there are no per-run reports to link." }),
      el("div", { class: "scroll" }, table));
    applyFilter();
  }

  // ---------------------------------------------------------------- fit report
  async function fitReport() {
    const F = DATA.fit, fit = F.fit;
    problemsBanner(F.problems);
    const info = el("div", { class: "cards" });
    info.append(kvTable("Fit", [{ scenario: fit.scenario, data: fit.data, rows: fit.rows, loss: fit.loss && fit.loss.kind, window_start_s: fit.window_s && fit.window_s[0], window_end_s: fit.window_s && fit.window_s[1], cost_start: fit.cost_start, cost_fitted: fit.cost_fitted, residual_std: fit.residual_std, degrees_of_freedom: fit.degrees_of_freedom, wall_time_s: fit.wall_time_s }], "", [""]));
    if (fit.stopping) info.append(kvTable("Stopping", [fit.stopping], "stopping", [""]));
    main.append(el("h2", { text: "Fit" }), info);
    const warnings = fit.warnings || [];
    main.append(el("h2", { text: "Warnings" }), warnings.length
      ? el("div", { class: "warnings", id: "warnings" }, el("ul", {}, ...warnings.map((w) => el("li", { text: w }))))
      : el("div", { class: "note", id: "warnings", text: "None." }));

    const params = fit.parameters || [];
    const pt = sortableTable([
      { label: "key", value: (p) => p.key },
      { label: "start", value: (p) => p.start },
      { label: "fitted", value: (p) => p.value },
      { label: "std error", value: (p) => p.std_error },
      { label: "relative", value: (p) => p.relative_std_error },
      { label: "95 % CI low", value: (p) => p.ci95 && p.ci95[0] },
      { label: "95 % CI high", value: (p) => p.ci95 && p.ci95[1] },
      { label: "bound low", value: (p) => p.bounds && p.bounds[0] },
      { label: "bound high", value: (p) => p.bounds && p.bounds[1] },
      { label: "at bound", value: (p) => p.at_bound },
    ], params, { id: "parameters" });
    main.append(el("h2", { text: "Parameters" }), pt);

    const corr = fit.correlation;
    if (corr && corr.keys) {
      const t = el("table", { id: "correlation" }, el("thead", {}, el("tr", {}, el("th", { text: "" }), ...corr.keys.map((k) => el("th", { text: k })))));
      const body = el("tbody");
      corr.keys.forEach((k, i) => body.append(el("tr", {}, el("td", { text: k }), ...corr.matrix[i].map((v) => {
        const a = Math.min(1, Math.abs(v || 0));
        const bg = v >= 0 ? "rgba(209,73,91," + a * 0.7 + ")" : "rgba(31,95,191," + a * 0.7 + ")";
        return el("td", { class: "num", style: "background:" + bg, text: fmt(v) });
      }))));
      t.append(body);
      main.append(el("h2", { text: "Correlation of the estimates" }), t, el("div", { class: "note", text: "|r| near 1: the data do not separate the two parameters." }));
    }
    if (fit.signals) {
      main.append(el("h2", { text: "Signals" }), sortableTable([
        { label: "signal", value: (s) => s.signal }, { label: "weight", value: (s) => s.weight }, { label: "rows", value: (s) => s.rows },
        { label: "rms at start", value: (s) => s.rms_start }, { label: "rms fitted", value: (s) => s.rms_fitted }, { label: "noise std (from data)", value: (s) => s.noise_std_estimate },
      ], fit.signals, { id: "signals" }));
    }

    const tr = F.traces;
    api.plots = [];
    if (tr) {
      const [start, fitted, data] = await Promise.all([unpack(tr.start), unpack(tr.fitted), unpack(tr.data)]);
      main.append(el("h2", { text: "Traces: data, start and fitted" }), el("div", { class: "note", text: "Data file: " + tr.data_file + ". The model re-simulated from fitted.toml at the start values and at the fitted values." }));
      const plots = [];
      let syncing = false;
      const sync = (u, key) => {
        if (key !== "x" || syncing) return;
        syncing = true;
        try { for (const p of plots) if (p !== u) p.setScale("x", { min: u.scales.x.min, max: u.scales.x.max }); } finally { syncing = false; }
      };
      for (const s of tr.signals) {
        const unit = unitOf(s);
        const tables = [];
        if (start && start.cols[s]) tables.push(decimate(start, [s], -Infinity, Infinity, 4000));
        if (fitted && fitted.cols[s]) tables.push(decimate(fitted, [s], -Infinity, Infinity, 4000));
        tables.push(decimate(data, [s], -Infinity, Infinity, 1e9));
        const joined = uPlot.join(tables);
        const holder = el("div", { class: "plot", id: "plot-fit-" + s });
        main.append(holder);
        plots.push(new uPlot({
          title: s, width: plotWidth(), height: 260, scales: { x: { time: false } },
          cursor: { sync: { key: "flpec-fit" } }, hooks: { setScale: [sync] },
          axes: [{ label: "t [s]" }, { label: "[" + unit + "]", size: 70, values: tickValues }],
          series: [{ label: "t [s]", value: (u, v) => (v == null ? "" : v.toFixed(6)) },
            { label: "start", stroke: "#888", dash: [6, 4], width: 1.25, spanGaps: true, value: (u, v) => fmt(v) },
            { label: "fitted", stroke: COLORS[0], width: 1.5, spanGaps: true, value: (u, v) => fmt(v) },
            { label: "data", stroke: COLORS[1], paths: () => null, points: { show: true, size: 3, fill: COLORS[1] }, value: (u, v) => fmt(v) }],
        }, joined, holder));
        const rs = "residual_start_" + s, rf = "residual_fitted_" + s;
        const holder2 = el("div", { class: "plot", id: "plot-residual-" + s });
        main.append(holder2);
        plots.push(new uPlot({
          title: "Residual of " + s + " (model \u2212 data)", width: plotWidth(), height: 200, scales: { x: { time: false } },
          cursor: { sync: { key: "flpec-fit" } }, hooks: { setScale: [sync] },
          axes: [{ label: "t [s]" }, { label: "[" + unit + "]", size: 70, values: tickValues }],
          series: [{ label: "t [s]", value: (u, v) => (v == null ? "" : v.toFixed(6)) },
            { label: "at start", stroke: "#888", width: 1, points: { show: true, size: 3, fill: "#888" }, value: (u, v) => fmt(v) },
            { label: "fitted", stroke: COLORS[0], width: 1, points: { show: true, size: 3, fill: COLORS[0] }, value: (u, v) => fmt(v) }],
        }, decimate(data, [rs, rf], -Infinity, Infinity, 1e9), holder2));
      }
      api.plots = plots;
      api.zoom = (t0, t1) => { for (const p of plots) { syncing = true; p.setScale("x", { min: t0, max: t1 }); syncing = false; } };
    }
    if (F.fitted_toml) main.append(el("h2", { text: "fitted.toml" }), el("details", {}, el("summary", { text: "The fitted scenario (a full scenario file)" }), el("pre", { text: F.fitted_toml })));
  }

  // ---------------------------------------------------------------- dispatch
  (async () => {
    try {
      if (DATA.kind === "run") await runReport();
      else if (DATA.kind === "study") studyReport();
      else if (DATA.kind === "fit") await fitReport();
      api.ready = true;
    } catch (e) {
      banner.append(el("div", { class: "banner-bad", text: "The report could not be drawn: " + e }));
      throw e;
    }
  })();
})();
