/* slipadapt explorer: the page written by `slipadapt explore` (issue 16).
 *
 * It reads the payload in <script id="payload"> (docs/explorer.md), draws with
 * Plotly (inlined above this script) and makes no network request.
 * window.slipadapt exposes the state, the timings and a few hooks for the
 * browser tests (tests/test_explorer_browser.py).
 */
"use strict";
(function () {
  const T_SCRIPT = performance.now();
  const P = JSON.parse(document.getElementById("payload").textContent);
  const T_PARSED = performance.now();
  const ALPHA = P.grid.alpha, KS = P.grid.stiffness;
  const NA = ALPHA.length, NK = KS.length, NS = NA * NK;
  const END = ["success", "exhausted", "unsuitable"];
  const END_TEXT = ["reached stable locomotion", "used every episode without reaching stable locomotion",
                    "a parameter left its allowed range; the lifetime was terminated"];
  const PINK = "#ff3ea5", COLUMNS = ["I,F,F", "I,F,U", "I,U,F", "I,U,U", "D,F,F", "D,F,U", "D,U,F", "D,U,U"];
  const CONFIG = {displaylogo: false, responsive: true, modeBarButtonsToRemove: ["lasso2d", "select2d"]};
  const timings = {ready_ms: null, script_ms: T_SCRIPT, parsed_ms: T_PARSED, maps: [], lifetimes: [], errors: [],
                   steps: {}};
  const mark = (name) => { timings.steps[name] = performance.now(); };
  const api = {payload: P, timings: timings, state: {}, current: null};
  window.slipadapt = api;

  const $ = (id) => document.getElementById(id);
  const el = (tag, attrs, ...kids) => {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "class") e.className = v; else if (k === "text") e.textContent = v; else e.setAttribute(k, v);
    }
    for (const kid of kids) e.append(kid);
    return e;
  };
  const fmt = (v, d) => (v === null || v === undefined || Number.isNaN(v)) ? "–" : Number(v).toFixed(d);
  const pct = (n) => fmt(100 * n / NS, 2) + "%";
  const frames = () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));

  /* ---- packed arrays: base64 of zlib-compressed little-endian bytes ---- */
  const TYPES = {uint8: Uint8Array, int16: Int16Array, uint16: Uint16Array, int32: Int32Array,
                 float32: Float32Array, float64: Float64Array};
  const inflated = new Map();
  function inflate(block) {
    if (!inflated.has(block)) {
      inflated.set(block, (async () => {
        const bin = atob(block.data), bytes = new Uint8Array(bin.length);
        for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
        const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
        return new TYPES[block.dtype](await new Response(stream).arrayBuffer());
      })());
    }
    return inflated.get(block);
  }

  // the pool of large blocks follows this script in the page: read it once the document is parsed
  const poolReady = new Promise((resolve) => {
    const read = () => resolve(JSON.parse(document.getElementById("pool").textContent));
    if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", read); else read();
  });
  const pooled = async (i) => inflate((await poolReady)[i]);
  const decoded = new Map();
  function codes(block) {  // outcome codes, four to a byte (explorer_data.packed_codes), decoded at once
    if (!decoded.has(block)) {
      const bin = atob(block.data), n = block.shape.reduce((a, b) => a * b, 1), out = new Uint8Array(n);
      for (let i = 0; i < n; i++) out[i] = (bin.charCodeAt(i >> 2) >> ((i & 3) << 1)) & 3;
      decoded.set(block, out);
    }
    return decoded.get(block);
  }

  /* ---- the grid of starts: start s is (ALPHA[s / NK], KS[s % NK]) ---- */
  const startOf = (ia, ik) => ia * NK + ik;
  const nearest = (values, v) => {
    let best = 0;
    for (let i = 1; i < values.length; i++) if (Math.abs(values[i] - v) < Math.abs(values[best] - v)) best = i;
    return best;
  };
  const baseZ = [];
  for (let ik = 0; ik < NK; ik++) {
    const row = [];
    for (let ia = 0; ia < NA; ia++) row.push(P.baseline.distance[startOf(ia, ik)]);
    baseZ.push(row);
  }
  const background = (showscale) => ({
    type: "heatmap", x: ALPHA, y: KS, z: baseZ, colorscale: "Viridis", showscale: showscale,
    colorbar: {title: {text: "baseline D (m)", side: "right"}, thickness: 12},
    hovertemplate: "α %{x:.2f}°<br>k %{y:.0f} N/m<br>baseline D %{z:.2f} m<extra></extra>",
  });
  const mapAxes = {
    xaxis: {title: {text: "attack angle α (deg)"}, range: [ALPHA[0] - 1, ALPHA[NA - 1] + 1]},
    yaxis: {title: {text: "stiffness k (N/m)"}},
    margin: {l: 64, r: 10, t: 56, b: 48}, showlegend: true, height: 440,
    legend: {orientation: "h", x: 0, y: 1.0, yanchor: "bottom", font: {size: 11}},
  };

  /* ---- learners: a rule set of a sweep, or an (angle, stiffness) pair ---- */
  const ruleIndex = new Map(P.sweeps.angle.rules.map((r, i) => [r, i]));
  const paperRank = (table, rule) => {
    const i = table.findIndex((row) => row[0] === rule);
    return i < 0 ? null : {rank: i + 1, rate: table[i][1]};
  };

  function sweepLearner(parameter, i) {
    const sw = P.sweeps[parameter], rule = sw.rules[i];
    const paper = paperRank(parameter === "angle" ? P.paper.table1 : P.paper.table2, rule);
    return {
      kind: parameter, index: i, key: parameter + "/" + i,
      title: (parameter === "angle" ? "Angle" : "Stiffness") + " rule set [" + rule + "]",
      angleRule: parameter === "angle" ? rule : null, stiffnessRule: parameter === "stiffness" ? rule : null,
      successes: sw.successes[i], rank: sw.rank[i] + " of " + sw.rules.length,
      paper: paper ? fmt(paper.rate, 2) + "% (Table " + (parameter === "angle" ? 1 : 2) + ", rank " + paper.rank + ")"
                   : "not among the paper's top 5 (Table " + (parameter === "angle" ? 1 : 2) + ")",
      end: async () => codes(sw.end).subarray(i * NS, (i + 1) * NS),
      stored: async (s) => ({episodes: (await pooled(sw.episodes))[i * NS + s],
                             final: (await pooled(sw.final))[i * NS + s]}),
      finalName: parameter === "angle" ? "α" : "k",
    };
  }

  function pairLearner(row, label) {
    const ia = ruleIndex.get(row.angle_rule), is = ruleIndex.get(row.stiffness_rule);
    return {
      kind: "pair", index: [ia, is], key: "pair/" + ia + "/" + is,
      title: label + ": [" + row.angle_rule + "] + [" + row.stiffness_rule + "]",
      angleRule: row.angle_rule, stiffnessRule: row.stiffness_rule, successes: row.successes,
      rank: row.rank ? row.rank + " of " + P.search.pairs + " searched pairs"
            : row.angle_rank ? "angle rank " + row.angle_rank + ", stiffness rank " + row.stiffness_rank
                               + " (" + (row.source === "ours" ? "our" : "the paper's") + " top 5)"
            : "– (not searched)",
      paper: row.paper_rate !== null && row.paper_rate !== undefined ? fmt(row.paper_rate, 2) + "%"
             : (row.source === "paper" ? "not among Table 3's five" : "–"),
      end: row.end ? async () => codes(row.end) : null,
      stored: null,
    };
  }

  /* ---- selection: numbers, map, lifetime ---- */
  const state = api.state;
  let mapEnd = null;

  function numbers(L) {
    const b = P.baseline;
    $("sel-title").textContent = L.title;
    $("sel-successes").textContent = L.successes === null || L.successes === undefined ? "–" : String(L.successes);
    $("sel-rate").textContent = L.successes === null || L.successes === undefined ? "–" : pct(L.successes);
    $("sel-rank").textContent = L.rank;
    $("sel-paper").textContent = L.paper;
    $("sel-baseline").textContent = b.stable_count + " of " + b.total + " = " + fmt(b.success_rate, 2) + "%";
    $("sel-paper-baseline").textContent = P.paper.baseline_stable + " of " + P.paper.baseline_total + " = "
      + fmt(P.paper.baseline_rate, 2) + "%";
  }

  // the outcome of every start as a heatmap over the background (one image, quick to redraw); the gaps
  // between cells leave a pink square per failing start, as the paper's Figs. 4B, 6B and 7 mark them
  const OUTCOME_SCALE = [[0, "rgba(255,255,255,0.0)"], [0.3333, "rgba(255,255,255,0.0)"], [0.3334, PINK],
                         [0.6666, PINK], [0.6667, "#7a0040"], [1, "#7a0040"]];
  function mapTraces(end) {
    const z = [], text = [];
    for (let ik = 0; ik < NK; ik++) {
      const row = new Array(NA);
      for (let ia = 0; ia < NA; ia++) row[ia] = end[startOf(ia, ik)];
      z.push(row);
    }
    const legend = (name, color) => ({type: "scatter", mode: "markers", name: name, x: [null], y: [null],
                                      marker: {symbol: "square", size: 9, color: color}, hoverinfo: "skip"});
    return [background(true),
            {type: "heatmap", x: ALPHA, y: KS, z: z, zmin: 0, zmax: 2, colorscale: OUTCOME_SCALE, showscale: false,
             xgap: 3, ygap: 3, customdata: z.map((row) => row.map((v) => END[v])),
             hovertemplate: "α %{x:.2f}°, k %{y:.0f} N/m: %{customdata}<extra></extra>"},
            legend("no stable solution", PINK), legend("unsuitable (left the range)", "#7a0040"),
            selectedTrace()];
  }

  function selectedTrace() {
    const s = state.start;
    return {type: "scatter", mode: "markers", name: "chosen start", hoverinfo: "skip",
            x: s === undefined || s === null ? [] : [ALPHA[Math.floor(s / NK)]],
            y: s === undefined || s === null ? [] : [KS[s % NK]],
            marker: {size: 15, color: "rgba(0,0,0,0)", line: {width: 3, color: "#ffd400"}}};
  }

  async function select(L, t0) {
    t0 = t0 === undefined ? performance.now() : t0;
    state.learner = L;
    numbers(L);
    const map = $("map");
    if (!L.end) {
      mapEnd = null;
      $("sel-map-successes").textContent = "–";
      await Plotly.react(map, [background(true)], Object.assign({}, mapAxes, {
        title: {text: "map not stored for this pair (only the best " + ((P.search && P.search.best.length) || 0)
                      + " pairs' maps are held)", font: {size: 13}}}), CONFIG);
      $("map-note").textContent = "Run `slipadapt success --angle-rule \"" + L.angleRule + "\" --stiffness-rule \""
        + L.stiffnessRule + "\"" + options() + " --out DIR` for this pair's map.";
    } else {
      const end = await L.end();
      if (state.learner !== L) return;  // another choice came in meanwhile; it draws its own map
      mapEnd = end;
      mark("inflated");
      let n = 0;
      for (let s = 0; s < NS; s++) if (mapEnd[s] === 0) n++;
      $("sel-map-successes").textContent = String(n);
      await Plotly.react(map, mapTraces(mapEnd), Object.assign({}, mapAxes, {
        title: {text: n + " of " + NS + " starts reach stable locomotion (" + pct(n) + ")", font: {size: 13},
                y: 0.98}}),
        CONFIG);
      $("map-note").textContent = "Click a start to see its lifetime.";
    }
    await frames();
    if (state.learner !== L) return;
    timings.maps.push(performance.now() - t0);
    if (state.start !== undefined && state.start !== null) await showStart(state.start);
  }

  function command(L, s) {
    const a = ALPHA[Math.floor(s / NK)], k = KS[s % NK];
    const parts = ["slipadapt lifetime --alpha " + repr(a) + " --stiffness " + repr(k)];
    if (L.angleRule) parts.push("--angle-rule \"" + L.angleRule + "\"");
    if (L.stiffnessRule) parts.push("--stiffness-rule \"" + L.stiffnessRule + "\"");
    return parts.join(" ") + options();
  }
  // the options that give a command the stored settings (explorer_data.lifetime_options)
  const options = () => P.commands.lifetime.map((v) => " " + v).join("");
  // the shortest text that reads back as the same double, as Python's repr writes it
  const repr = (v) => { const t = String(v); return /[.e]/.test(t) ? t : t + ".0"; };

  async function lifeOf(L, s) {
    const block = P.lifetimes[L.key];
    if (!block) return null;
    const [episodes, alpha, stiffness, distance, stable] = await Promise.all(
      [block.episodes, block.alpha, block.stiffness, block.distance, block.stable].map(pooled));
    let off = 0;
    for (let i = 0; i < s; i++) off += episodes[i];
    const n = episodes[s];
    return {episodes: n, alpha: Array.from(alpha.subarray(off, off + n)),
            stiffness: Array.from(stiffness.subarray(off, off + n)),
            distance: Array.from(distance.subarray(off, off + n)), stable: Array.from(stable.subarray(off, off + n))};
  }

  async function showStart(s, t0) {
    t0 = t0 === undefined ? performance.now() : t0;
    state.start = s;
    const L = state.learner;
    const a = ALPHA[Math.floor(s / NK)], k = KS[s % NK];
    const map = $("map");
    if (map.data && map.data.length > 4) Plotly.restyle(map, {x: [selectedTrace().x], y: [selectedTrace().y]}, [4]);
    $("life").hidden = false;
    $("life-command").textContent = command(L, s);
    const end = mapEnd ? mapEnd[s] : null;
    const life = await lifeOf(L, s);
    if (state.learner !== L || state.start !== s) return;  // a later click won
    api.current = life === null ? null : Object.assign({start: s, alpha0: a, stiffness0: k, end: END[end]}, life);
    const head = "Start α = " + fmt(a, 3) + "°, k = " + fmt(k, 1) + " N/m";
    if (life === null) {
      let text = head + (end === null ? "" : ": " + END_TEXT[end]);
      if (L.stored) {
        const st = await L.stored(s);
        if (state.learner !== L || state.start !== s) return;
        text += " after " + st.episodes + (st.episodes === 1 ? " episode" : " episodes") + "; final " + L.finalName + " = "
          + (L.finalName === "α" ? fmt(st.final, 3) + "°" : fmt(st.final, 1) + " N/m") + ".";
      }
      $("life-summary").textContent = text;
      $("life-note").textContent = "This page holds every episode only for the featured learners (the best rule "
        + "sets of each sweep, the paper's tables and the pairs); run the command below to see this lifetime "
        + "episode by episode, or write the page with more: `slipadapt explore --lifetimes N`.";
      $("life-plots").hidden = true;
      $("life-table").replaceChildren();
    } else {
      $("life-summary").textContent = head + ": " + (end === null ? "" : END_TEXT[end] + " ") + "after "
        + life.episodes + " episode"
        + (life.episodes === 1 ? "" : "s") + ".";
      $("life-note").textContent = P.commands.environment ? "The command needs this directory's ground, wear and "
        + "load options too." : "";
      $("life-plots").hidden = false;
      await drawLife(life);
      if (state.learner !== L || state.start !== s) return;
    }
    await frames();
    timings.lifetimes.push(performance.now() - t0);
  }

  // an axis range around the values, ±5% of their mean where they do not change (a rule that keeps k fixed)
  const spread = (v) => {
    const lo = Math.min(...v), hi = Math.max(...v), pad = hi > lo ? 0.05 * (hi - lo) : 0.05 * Math.abs(hi) || 1;
    return [lo - pad, hi + pad];
  };

  async function drawLife(life) {
    const n = life.episodes, ep = Array.from({length: n}, (_, i) => i + 1);
    const colour = life.stable.map((v) => v ? "#1a9850" : "#d73027");
    const outcome = life.stable.map((v) => v ? "stable" : "fell");
    const path = [background(false),
      {type: "scatter", mode: "lines+markers", name: "episodes", x: life.alpha, y: life.stiffness,
       line: {color: "white", width: 1}, marker: {size: 7, color: colour, line: {width: 1, color: "white"}},
       customdata: ep.map((e, i) => [e, life.distance[i], outcome[i]]),
       hovertemplate: "episode %{customdata[0]}: α %{x:.3f}°, k %{y:.1f} N/m, D %{customdata[1]:.3f} m, "
                      + "%{customdata[2]}<extra></extra>"},
      {type: "scatter", mode: "markers", name: "start", x: life.alpha.slice(0, 1), y: life.stiffness.slice(0, 1),
       marker: {symbol: "diamond", size: 12, color: "#00c853", line: {width: 1, color: "black"}}},
      {type: "scatter", mode: "markers", name: "end", x: life.alpha.slice(-1), y: life.stiffness.slice(-1),
       marker: {symbol: "star", size: 15, color: "red", line: {width: 1, color: "black"}}}];
    const lifeAxes = Object.assign({}, mapAxes, {height: 380, title: {text: "the learner's path over the distance "
                                                         + "landscape", font: {size: 13}, y: 0.98}});
    const series = [
      {type: "scatter", mode: "lines+markers", name: "α (deg)", x: ep, y: life.alpha,
       marker: {color: colour, size: 7}, line: {color: "#4477aa"}},
      {type: "scatter", mode: "lines+markers", name: "k (N/m)", x: ep, y: life.stiffness, yaxis: "y2",
       marker: {color: colour, size: 7, symbol: "square"}, line: {color: "#aa7744", dash: "dot"}},
      {type: "bar", name: "D (m)", x: ep, y: life.distance, yaxis: "y3", marker: {color: colour}, opacity: 0.6}];
    const seriesAxes = {
      title: {text: "episode by episode (green: stable, red: fell)", font: {size: 13}, y: 0.98},
      xaxis: {title: {text: "episode"}, domain: [0, 0.88]},
      yaxis: {title: {text: "α (deg)"}, domain: [0.42, 1]},
      yaxis2: {title: {text: "k (N/m)"}, overlaying: "y", side: "right", anchor: "x", tickformat: ".0f",
               range: spread(life.stiffness)},
      yaxis3: {title: {text: "D (m)"}, domain: [0, 0.32]}, height: 380,
      margin: {l: 60, r: 64, t: 56, b: 44},
      legend: {orientation: "h", x: 0, y: 1.0, yanchor: "bottom", font: {size: 11}},
    };
    await Promise.all([Plotly.react($("life-path"), path, lifeAxes, CONFIG),
                       Plotly.react($("life-series"), series, seriesAxes, CONFIG)]);
    const rows = ep.map((e, i) => el("tr", {},
      el("td", {text: String(e)}), el("td", {text: fmt(life.alpha[i], 3)}), el("td", {text: fmt(life.stiffness[i], 1)}),
      el("td", {text: fmt(life.distance[i], 3)}), el("td", {class: life.stable[i] ? "good" : "bad", text: outcome[i]})));
    $("life-table").replaceChildren(el("thead", {}, el("tr", {}, ...["episode", "α (°)", "k (N/m)", "D (m)", "outcome"]
      .map((h) => el("th", {text: h})))), el("tbody", {}, ...rows));
  }

  /* ---- Figs. 4A / 6A and the sortable tables of rule sets ---- */
  function sweepPanel(parameter, chosen) {
    const sw = P.sweeps[parameter], n = sw.rules.length;
    const order = Array.from({length: n}, (_, i) => i).sort((a, b) => sw.column[a] - sw.column[b] || a - b);
    const pos = new Array(n);
    order.forEach((i, p) => { pos[i] = p; });
    const rate = sw.successes.map((v) => 100 * v / NS);
    const plotId = "sweep-" + parameter, tableId = "table-" + parameter;
    const panel = $("panel-" + parameter);
    panel.append(el("p", {class: "lead", text: (parameter === "angle" ? "Fig. 4A" : "Fig. 6A") + ": the success rate "
      + "of all " + n + " " + parameter + " rule sets, grouped by their first three rules. Click a point or a row."}),
      el("div", {id: plotId, class: "plot wide"}));
    const paperMarks = Object.keys(sw.paper).map(Number);
    const topMarks = sw.rank.map((r, i) => [r, i]).filter(([r]) => r <= 5).map(([, i]) => i);
    const traces = [
      {type: "scatter", mode: "markers", name: "rule sets", x: pos, y: rate, customdata: sw.rules.map((r, i) => i),
       text: sw.rules, marker: {size: 5, color: sw.column, colorscale: "Portland", cmin: 0, cmax: 7},
       hovertemplate: "%{text}<br>%{y:.2f}%<extra></extra>"},
      {type: "scatter", mode: "markers", name: "our top 5", x: topMarks.map((i) => pos[i]), y: topMarks.map((i) => rate[i]),
       customdata: topMarks, marker: {size: 14, color: "rgba(0,0,0,0)", line: {width: 2, color: "red"}}, hoverinfo: "skip"},
      {type: "scatter", mode: "markers", name: "the paper's top 5", x: paperMarks.map((i) => pos[i]),
       y: paperMarks.map((i) => rate[i]), customdata: paperMarks, marker: {symbol: "x", size: 8, color: "black"},
       hoverinfo: "skip"},
      {type: "scatter", mode: "markers", name: "chosen", hoverinfo: "skip",
       x: chosen === undefined ? [] : [pos[chosen]], y: chosen === undefined ? [] : [rate[chosen]],
       marker: {size: 16, color: "rgba(0,0,0,0)", line: {width: 3, color: "#ffd400"}}}];
    const layout = {
      xaxis: {tickvals: COLUMNS.map((_, c) => (c + 0.5) * n / 8), ticktext: COLUMNS, title: {text: "R1, R2, R3"}},
      yaxis: {title: {text: "success rate (%)"}, range: [0, 100]}, margin: {l: 56, r: 10, t: 10, b: 44},
      shapes: [{type: "line", xref: "paper", x0: 0, x1: 1, y0: P.baseline.success_rate, y1: P.baseline.success_rate,
                line: {color: "red", width: 1.5}}],
      legend: {orientation: "h", y: 1.12, font: {size: 11}}, height: 300,
    };
    const plot = $(plotId);
    const drawn = Plotly.newPlot(plot, traces, layout, CONFIG).then(() => {
      plot.on("plotly_click", (ev) => {
        const pt = ev.points[0];
        if (pt && pt.customdata !== undefined) chooseRule(parameter, pt.customdata, performance.now());
      });
    });
    const head = ["rank", "R1", "R2", "R3", "R4", "R5", "successes", "rate (%)", "paper (%)"];
    const keys = [(i) => sw.rank[i], ...[0, 1, 2].map((c) => (i) => sw.rules[i].split(", ")[c]),
                  ...[3, 4].map((c) => (i) => Number(sw.rules[i].split(", ")[c])),
                  (i) => sw.successes[i], (i) => sw.successes[i], (i) => sw.paper[i] === undefined ? -1 : sw.paper[i]];
    const esc = (t) => String(t).replace(/&/g, "&amp;").replace(/</g, "&lt;");
    const body = el("tbody", {});
    body.innerHTML = sw.rules.map((rule, i) => "<tr data-index=\"" + i + "\"><td>" + sw.rank[i] + "</td><td>"
      + rule.split(", ").map(esc).join("</td><td>") + "</td><td>" + sw.successes[i] + "</td><td>" + fmt(rate[i], 2)
      + "</td><td>" + (sw.paper[i] === undefined ? "" : fmt(sw.paper[i], 2)) + "</td></tr>").join("");
    const rowOf = Array.from(body.children);
    let sortKey = null, ascending = true;
    const sortBy = (c) => {
      ascending = c === sortKey ? !ascending : c === 0 || typeof keys[c](0) === "string";
      sortKey = c;
      const idx = Array.from({length: n}, (_, i) => i);
      const key = keys[c];
      idx.sort((a, b) => {
        const ka = key(a), kb = key(b);
        const d = typeof ka === "string" ? ka.localeCompare(kb) : ka - kb;
        return (ascending ? d : -d) || sw.rank[a] - sw.rank[b];
      });
      body.replaceChildren(...idx.map((i) => rowOf[i]));
      ths.forEach((th, j) => th.setAttribute("aria-sort", j === c ? (ascending ? "ascending" : "descending") : "none"));
    };
    const ths = head.map((h, c) => {
      const th = el("th", {text: h, title: "sort by " + h, role: "button"});
      th.addEventListener("click", () => sortBy(c));
      return th;
    });
    const filter = el("input", {type: "search", placeholder: "filter, e.g. Increase, Unfixed, 0.67", id: "filter-" + parameter,
                                "aria-label": "filter rule sets"});
    // each comma-separated term must equal one of a rule set's five fields ("Fixed" is not "Unfixed")
    const fields = sw.rules.map((r) => r.toLowerCase().split(", "));
    filter.addEventListener("input", () => {
      const q = filter.value.toLowerCase().split(",").map((t) => t.trim()).filter(Boolean);
      for (let i = 0; i < n; i++) {
        const f = fields[i].slice();
        rowOf[i].hidden = !q.every((t) => { const j = f.indexOf(t); if (j < 0) return false; f[j] = null; return true; });
      }
    });
    body.addEventListener("click", (ev) => {
      const tr = ev.target.closest("tr");
      if (tr) chooseRule(parameter, Number(tr.dataset.index), ev.timeStamp);
    });
    const table = el("table", {id: tableId, class: "rules"}, el("thead", {}, el("tr", {}, ...ths)), body);
    panel.append(filter, el("div", {class: "scroll"}, table));
    sortBy(0);
    if (chosen !== undefined) rowOf[chosen].classList.add("chosen");
    panels[parameter] = {plot: plot, drawn: drawn, rowOf: rowOf, pos: pos, rate: rate};
  }
  const panels = {};

  async function chooseRule(parameter, i, t0) {
    if (!panels[parameter]) await openTab(parameter);
    const p = panels[parameter];
    for (const tr of document.querySelectorAll("tr.chosen")) tr.classList.remove("chosen");
    p.rowOf[i].classList.add("chosen");
    await select(sweepLearner(parameter, i), t0);
    await p.drawn;
    await Plotly.restyle(p.plot, {x: [[p.pos[i]]], y: [[p.rate[i]]]}, [3]);
    for (const [other, q] of Object.entries(panels)) {
      if (other !== parameter) q.drawn.then(() => Plotly.restyle(q.plot, {x: [[]], y: [[]]}, [3]));
    }
  }

  /* ---- pairs: Table 3 / Fig. 7 and the search ---- */
  // a click on a row of a table of pairs marks it chosen and hands its index and time stamp to pick
  function onRowClick(body, pick) {
    body.addEventListener("click", (ev) => {
      const tr = ev.target.closest("tr");
      if (!tr) return;
      for (const c of document.querySelectorAll("tr.chosen")) c.classList.remove("chosen");
      tr.classList.add("chosen");
      pick(Number(tr.dataset.index), ev.timeStamp);
    });
  }
  function pairsPanel() {
    const panel = $("panel-pairs");
    panel.append(el("p", {class: "lead", text: "Table 3 and Fig. 7: every pair of a top-5 angle rule set with a top-5 "
      + "stiffness rule set, ours and the paper's. The paper's rate is given where the paper prints one."}));
    const rows = P.combine.map((row, j) => el("tr", {"data-index": String(j)},
      el("td", {text: row.source}), el("td", {text: String(row.angle_rank)}), el("td", {text: String(row.stiffness_rank)}),
      el("td", {text: row.angle_rule}), el("td", {text: row.stiffness_rule}), el("td", {text: String(row.successes)}),
      el("td", {text: fmt(100 * row.successes / NS, 2)}),
      el("td", {text: row.paper_rate === null ? "" : fmt(row.paper_rate, 2)})));
    const body = el("tbody", {}, ...rows);
    onRowClick(body, (j, t0) => {
      const row = P.combine[j];
      select(pairLearner(row, "Pair (" + (row.source === "ours" ? "our" : "the paper's") + " ranks " + row.angle_rank
                         + " × " + row.stiffness_rank + ")"), t0);
    });
    panel.append(el("div", {class: "scroll"}, el("table", {id: "table-pairs", class: "rules"},
      el("thead", {}, el("tr", {}, ...["source", "angle rank", "stiffness rank", "angle rule set", "stiffness rule set",
                                         "successes", "rate (%)", "paper (%)"].map((h) => el("th", {text: h})))), body)));
  }

  async function searchPanel() {
    const S = P.search, panel = $("panel-search");
    panel.append(el("p", {class: "lead", text: "§3.4's search: " + S.completed + " of 640,000 pairs over the grid. "
      + "Rows: angle rule set, columns: stiffness rule set, in the order of the sweeps. Click a cell; the maps of the "
      + S.best.length + " best pairs are held."}), el("div", {id: "search-table", class: "plot square"}));
    const table = await pooled(S.table), N = S.n_rules, z = [];
    for (let r = 0; r < N; r++) {
      const row = new Array(N);
      for (let c = 0; c < N; c++) { const v = table[r * N + c]; row[c] = v === S.not_searched ? null : 100 * v / NS; }
      z.push(row);
    }
    const plot = $("search-table");
    await Plotly.newPlot(plot, [{type: "heatmap", z: z, colorscale: "Viridis", zmin: 0, zmax: 100,
      colorbar: {title: {text: "success (%)"}}, hovertemplate: "angle %{y}, stiffness %{x}: %{z:.2f}%<extra></extra>"}],
      {xaxis: {title: {text: "stiffness rule set"}}, yaxis: {title: {text: "angle rule set"}},
       margin: {l: 60, r: 10, t: 10, b: 44}, height: 520}, CONFIG);
    const best = new Map(S.best.map((row) => [row.pair, row]));
    const rankOf = (count) => { let above = 0; for (const v of table) if (v !== S.not_searched && v > count) above++;
                                return above + 1; };
    // rows: angle rule set, columns: stiffness rule set, pair p = 800 · angle index + stiffness index
    plot.on("plotly_click", (ev) => {
      const pt = ev.points[0], p = pt.y * N + pt.x, count = table[p];
      const angle = P.sweeps.angle.rules[pt.y], stiffness = P.sweeps.stiffness.rules[pt.x];
      const searched = count !== S.not_searched;
      const table3 = P.combine.find((r) => r.angle_rule === angle && r.stiffness_rule === stiffness);
      const row = Object.assign({source: "search", angle_rule: angle, stiffness_rule: stiffness,
        successes: searched ? count : null, angle_rank: null, stiffness_rank: null, paper_rate: null, end: null},
        table3 || {}, best.get(p) || {});
      row.rank = searched ? rankOf(count) : null;
      select(pairLearner(row, searched ? "Searched pair" : table3 ? "Table 3 pair, not in the search"
                                                     : "Pair not searched"), performance.now());
    });
    const rows = S.best.map((row, j) => el("tr", {"data-index": String(j)}, el("td", {text: String(row.rank)}),
      el("td", {text: row.angle_rule}), el("td", {text: row.stiffness_rule}), el("td", {text: String(row.successes)}),
      el("td", {text: fmt(100 * row.successes / NS, 2)})));
    const body = el("tbody", {}, ...rows);
    onRowClick(body, (j, t0) => select(pairLearner(S.best[j], "Searched pair"), t0));
    panel.append(el("div", {class: "scroll"}, el("table", {id: "table-search", class: "rules"},
      el("thead", {}, el("tr", {}, ...["rank", "angle rule set", "stiffness rule set", "successes", "rate (%)"]
        .map((h) => el("th", {text: h})))), body)));
  }

  /* ---- the studies of issues 7–10, where they were run ---- */
  const simpleTable = (id, head, rows) => el("div", {class: "scroll short"}, el("table", {id: id, class: "rules"},
    el("thead", {}, el("tr", {}, ...head.map((h) => el("th", {text: h})))),
    el("tbody", {}, ...rows.map((r) => el("tr", {}, ...r.map((v) => el("td", {text: v})))))));

  function robustnessPanel() {
    const R = P.sections.robustness, panel = $("panel-robustness");
    const label = (c) => c.name + " (" + c.reading + (c.seed === null || c.seed === undefined ? "" : ", seed " + c.seed) + ")";
    panel.append(el("p", {class: "lead", text: R.verdict}), el("div", {id: "robustness-plot", class: "plot wide"}),
      simpleTable("table-robustness", ["condition", "integrator", "Δt (s)", "baseline stable", "Fig. 7 pair (%)",
                                       "Spearman ρ angle", "Spearman ρ stiffness"],
        R.conditions.map((c) => [label(c), c.integrator, c.dt === null || c.dt === undefined ? "–" : String(c.dt), fmt(c.baseline_stable, 1),
                                 fmt(c.fig7_success_rate, 2), fmt(c.spearman_angle, 3), fmt(c.spearman_stiffness, 3)])));
    return Plotly.newPlot($("robustness-plot"), [{type: "bar", x: R.conditions.map(label),
      y: R.conditions.map((c) => c.fig7_success_rate), name: "Fig. 7 pair", marker: {color: "#4477aa"}}],
      {yaxis: {title: {text: "Fig. 7 pair's success (%)"}, range: [0, 100]}, height: 320,
       shapes: [{type: "line", xref: "paper", x0: 0, x1: 1, y0: P.paper.fig7_rate, y1: P.paper.fig7_rate,
                 line: {color: "black", dash: "dash"}}],
       annotations: [{xref: "paper", x: 1, y: P.paper.fig7_rate, text: "paper " + P.paper.fig7_rate + "%",
                      showarrow: false, yshift: 10, xanchor: "right"}], margin: {l: 56, r: 10, t: 10, b: 120}}, CONFIG);
  }

  function environmentPanel() {
    const E = P.sections.environment, panel = $("panel-environment");
    const families = [...new Set(E.conditions.map((c) => c.family))];
    panel.append(el("p", {class: "lead", text: "Issue 8's study: each learner's success rate on changing ground, "
      + "ageing legs and a load, by condition (mean over the seeds)."}));
    const draws = [];
    for (const fam of families) {
      const conds = E.conditions.filter((c) => c.family === fam);
      const learners = [...new Set(conds.flatMap((c) => c.results.map((r) => r.learner)))];
      const id = "environment-" + fam.replace(/[^a-z0-9]+/gi, "-");
      panel.append(el("h3", {text: fam}), el("div", {id: id, class: "plot wide"}));
      draws.push(Plotly.newPlot($(id), learners.map((name) => ({type: "scatter", mode: "lines+markers", name: name,
        x: conds.map((c) => c.name), y: conds.map((c) => (c.results.find((r) => r.learner === name) || {}).success_rate)})),
        {yaxis: {title: {text: "success (%)"}, range: [0, 100]}, height: 300, margin: {l: 56, r: 10, t: 10, b: 60}},
        CONFIG));
    }
    return Promise.all(draws);
  }

  function learnersPanel() {
    const Lr = P.sections.learners, panel = $("panel-learners");
    const rows = Lr.rows.concat(Lr.paper);
    panel.append(el("p", {class: "lead", text: "Issue 9's campaign (" + Lr.seeds + " seed(s), " + Lr.budget
      + " candidates each): the best candidate of each run on its training starts and on held-out starts. Goal "
      + Lr.goal + "% held out" + ((Lr.goal_met_by || []).length ? ", met by " + Lr.goal_met_by.join(", ") : ", not met") + "."}),
      el("div", {id: "learners-plot", class: "plot wide"}),
      simpleTable("table-learners", ["family", "method", "training (%)", "held out, Euler (%)", "held out, exact (%)",
                                     "candidate"],
        rows.map((r) => [r.family, String(r.method), fmt(r.training, 2), fmt(r.held_out, 2), fmt(r.held_out_exact, 2),
                         r.candidate])));
    return Plotly.newPlot($("learners-plot"), [
      {type: "bar", name: "training", x: rows.map((r) => r.family + " · " + r.method), y: rows.map((r) => r.training)},
      {type: "bar", name: "held out (Euler)", x: rows.map((r) => r.family + " · " + r.method), y: rows.map((r) => r.held_out)}],
      {barmode: "group", yaxis: {title: {text: "success (%)"}, range: [0, 100]}, height: 320,
       margin: {l: 56, r: 10, t: 10, b: 120}}, CONFIG);
  }

  async function gaitsPanel() {
    const G = P.sections.gaits, panel = $("panel-gaits");
    const [height, nfixed] = await Promise.all([inflate(G.stable_height), inflate(G.n_fixed)]);
    const na = G.alpha.length, nk = G.stiffness.length;
    const grid = (arr, f) => Array.from({length: nk}, (_, ik) => Array.from({length: na}, (_, ia) => f(arr[ia * nk + ik])));
    const s = G.summary;
    panel.append(el("p", {class: "lead", text: "Issue 10: periodic gaits of the apex return map (" + G.integrator
      + " stance) over " + na + " × " + nk + " (α, k): " + s.with_fixed_point + " cells have a periodic gait, "
      + s.with_stable_gait + " a self-stable one, and from " + s.start_in_basin + " the paper's start reaches it. "
      + "Colour: the stable gait's apex height; grey: one (light) or two or more (dark) periodic gaits, none "
      + "stable; white: none."}),
      el("div", {id: "gaits-plot", class: "plot wide"}),
      simpleTable("table-gaits", ["integrator", "stable for 10 s", "a stable gait", "start in its basin", "agree", "differ"],
        Object.entries(G.overlay).map(([name, c]) => [name, String(c.stable_10s), String(c.stable_gait),
                                                      String(c.start_in_basin), String(c.agree), String(c.differ)])));
    return Plotly.newPlot($("gaits-plot"), [
      {type: "heatmap", x: G.alpha, y: G.stiffness, z: grid(nfixed, (v) => Math.min(v, 2)), zmin: 0, zmax: 2,
       colorscale: [[0, "#ffffff"], [0.5, "#c8c8c8"], [1, "#8c8c8c"]], showscale: false, name: "fixed points",
       hovertemplate: "α %{x:.2f}°, k %{y:.0f}: %{z} fixed point(s)<extra></extra>"},
      {type: "heatmap", x: G.alpha, y: G.stiffness, z: grid(height, (v) => Number.isNaN(v) ? null : v),
       colorscale: "Viridis", colorbar: {title: {text: "stable apex y* (m)"}},
       hovertemplate: "α %{x:.2f}°, k %{y:.0f}: y* %{z:.4f} m<extra></extra>"}],
      {xaxis: {title: {text: "attack angle α (deg)"}}, yaxis: {title: {text: "stiffness k (N/m)"}}, height: 420,
       margin: {l: 64, r: 10, t: 10, b: 48}}, CONFIG);
  }

  /* ---- tabs ---- */
  const HINTS = {search: "slipadapt reproduce --search", robustness: "slipadapt reproduce --robustness",
                 environment: "slipadapt environment --out DIR/environment", learners: "slipadapt reproduce --optimize",
                 gaits: "slipadapt reproduce --dynamics"};
  const builders = {stiffness: () => { sweepPanel("stiffness"); return panels.stiffness.drawn; }, pairs: pairsPanel,
                    search: searchPanel, robustness: robustnessPanel, environment: environmentPanel,
                    learners: learnersPanel, gaits: gaitsPanel};
  const built = new Set(["angle"]);
  const learnerTabs = new Set(["angle", "stiffness", "pairs", "search"]);
  async function openTab(name) {
    for (const b of document.querySelectorAll("nav button")) b.setAttribute("aria-selected", String(b.dataset.tab === name));
    for (const p of document.querySelectorAll("section.panel")) p.hidden = p.id !== "panel-" + name;
    $("viewer").hidden = !learnerTabs.has(name);
    document.querySelector("main").classList.toggle("single", !learnerTabs.has(name));
    state.tab = name;
    if (!built.has(name)) { built.add(name); await builders[name](); }
  }
  for (const b of document.querySelectorAll("nav button")) {
    const name = b.dataset.tab;
    const present = !(name in HINTS) || (name === "search" ? P.search : P.sections[name]);
    if (!present) {
      b.disabled = true;
      b.title = "not in this directory: run `" + HINTS[name] + "`";
      $("panel-" + name).append(el("p", {text: b.title}));
    }
    b.addEventListener("click", () => openTab(name));
  }

  /* ---- start ---- */
  window.addEventListener("error", (e) => timings.errors.push(String(e.message)));
  api.chooseRule = chooseRule;
  api.showStart = showStart;
  api.openTab = openTab;
  api.startOf = startOf;
  api.ready = (async () => {
    $("meta").textContent = "slipadapt " + P.meta.slipadapt_version + " · " + P.meta.integrator + " · results in "
      + P.meta.source + " · page written " + P.meta.created_utc;
    if (P.links.report) $("links").append(el("a", {href: P.links.report, text: "report"}));
    for (const a of P.links.animations) $("links").append(" · ", el("a", {href: a.href, text: "animation of " + a.label}));
    const best = P.sweeps.angle.rank.indexOf(1);
    await openTab("angle");
    sweepPanel("angle", best);
    mark("angle panel");
    const map = $("map");
    await select(sweepLearner("angle", best));
    mark("map");
    map.on("plotly_click", (ev) => {
      const pt = ev.points[0];
      if (!pt || !state.learner) return;
      const s = startOf(nearest(ALPHA, pt.x), nearest(KS, pt.y));
      if (s !== undefined && s !== null) showStart(s, performance.now());
    });
    await panels.angle.drawn;
    mark("drawn");
    timings.ready_ms = performance.now();
    document.body.dataset.ready = "true";
    // warm the browser's decompression while the reader looks, so the first lifetime is quick too
    setTimeout(() => { for (const i of Object.values(P.lifetimes[state.learner.key] || {})) pooled(i); }, 0);
  })().catch((e) => { timings.errors.push(String(e && e.stack || e)); console.error(e); });
})();
