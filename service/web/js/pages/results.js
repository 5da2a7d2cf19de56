// Results: the API's filters (the filter grammar, state, campaign), a sortable table, CSV export,
// a chart of any result field against any parameter, and the speed-against-accuracy chart.
import { getJson, download } from "../api.js";
import { el, replace, table, errorBox } from "../dom.js";
import { num, ns, um } from "../format.js";
import { xyChart, color } from "../charts.js";

const STATES = ["", "COMPLETE", "RUNNING", "QUEUED", "CANCELED", "EXECUTOR_ERROR", "SYSTEM_ERROR"];

// Parameters (x) and result fields (y) a chart can use: label, unit, value(row), scale to the unit.
const PARAMETERS = {
  "impactor.velocity": ["impact velocity V0", "m/s", (r) => r["impactor.velocity"]],
  "impactor.edge_distance": ["edge distance d", "µm", (r) => r["impactor.edge_distance"] * 1e6],
  "impactor.diameter": ["impactor diameter", "µm", (r) => r["impactor.diameter"] * 1e6],
  "mesh.fine_spacing": ["fine spacing", "µm", (r) => r["mesh.fine_spacing"] * 1e6],
};
const FIELDS = {
  peak_force: ["peak force", "N", (r) => r.result.peak_force],
  crack_area: ["crack area", "µm²", (r) => r.result.crack_area * 1e12],
  contact_time: ["contact time", "ns", (r) => r.result.contact_time * 1e9],
  broken_facets: ["broken facets", "count", (r) => r.result.broken_facets],
  rebound_velocity: ["rebound velocity", "m/s", (r) => r.result.rebound_velocity],
  chip_W: ["chip width W", "µm", (r) => (r.result.morphology.chip || {}).W * 1e6],
  chip_H: ["chip depth H", "µm", (r) => (r.result.morphology.chip || {}).H * 1e6],
  wall_time: ["wall time", "s", (r) => r.result.wall_time],
  nodes: ["nodes", "count", (r) => r.result.nodes],
  node_steps_per_second: ["speed", "node-steps/s", (r) => r.result.node_steps_per_second],
};

// Every other number in the rows: the campaign's own parameters (x) and every numeric field of
// result.json (y), labelled by their path, with the unit that result.json's naming implies (it is
// SI throughout; schemas/result.schema.json describes each field).
function unitOf(path) {
  const leaf = path.split(".").pop();
  const rules = [
    [/_deg$/, "deg"], [/(^|_)(ratio|share|relative|over|factor|error)/, "1"], [/^energy\./, "J"],
    [/time|seconds|interval|window|(^|_)dt/, "s"], [/force/, "N"], [/velocity|speed/, "m/s"],
    [/area/, "m²"], [/volume/, "m³"], [/density/, "kg/m³"], [/mass/, "kg"], [/omega/, "rad/s"],
    [/count|facets|nodes|tets|steps|boundaries|pieces|particles|nucleations|slivers|threads/, "count"],
    [/^(W|H)$|depth|radius|distance|spacing|width|size/, "m"],
  ];
  const name = path.startsWith("energy.") ? path : leaf;
  for (const [pattern, unit] of rules) if (pattern.test(name)) return unit;
  return "SI";
}

function numericLeaves(object, prefix, out) {
  for (const [key, value] of Object.entries(object || {})) {
    const path = prefix ? prefix + "." + key : key;
    if (typeof value === "number") out.add(path);
    else if (value && typeof value === "object" && !Array.isArray(value)) numericLeaves(value, path, out);
  }
  return out;
}

function pick(object, path) {
  return path.split(".").reduce((o, k) => (o === null || o === undefined ? undefined : o[k]), object);
}

function chartChoices(rows) {
  const x = Object.assign({}, PARAMETERS), y = Object.assign({}, FIELDS);
  const params = new Set();
  rows.forEach((r) => Object.entries(r.parameters || {}).forEach(([k, v]) => typeof v === "number" && params.add(k)));
  [...params].sort().forEach((k) => {
    if (!x[k]) x[k] = [k, unitOf(k), (r) => (r.parameters || {})[k]];
  });
  const leaves = new Set();
  rows.forEach((r) => numericLeaves(r.result, "", leaves));
  const curated = new Set(["peak_force", "crack_area", "contact_time", "broken_facets", "rebound_velocity",
    "morphology.chip.W", "morphology.chip.H", "wall_time", "nodes", "node_steps_per_second"]);
  [...leaves].filter((p) => !p.startsWith("scene.") && !curated.has(p)).sort().forEach((p) => {
    y["result." + p] = [p, unitOf(p), (r) => pick(r.result, p)];
  });
  return { x, y };
}

function query() {
  const q = new URLSearchParams(location.hash.split("?")[1] || "");
  return { filter: q.get("filter") || "", state: q.get("state") || "", campaign: q.get("campaign") || "" };
}

function apiQuery(q, format) {
  const p = new URLSearchParams();
  if (q.filter) p.set("filter", q.filter);
  if (q.state) p.set("state", q.state);
  if (q.campaign) p.set("campaign", q.campaign);
  p.set("limit", "100000");
  if (format) p.set("format", format);
  return "/api/v1/results?" + p.toString();
}

function filterForm(q) {
  const filter = el("input", { id: "filter", name: "filter", value: q.filter, size: 40,
    placeholder: "impactor.velocity>=300,result.morphology=chip", "aria-describedby": "filter-help" });
  const state = el("select", { id: "state", name: "state" },
    STATES.map((s) => el("option", { value: s, selected: s === q.state }, s || "any")));
  const campaign = el("input", { id: "campaign", name: "campaign", value: q.campaign, inputmode: "numeric", size: 6 });
  const form = el("form", { class: "filters", role: "search", "aria-label": "Filter results" },
    el("div", {}, el("label", { for: "filter" }, "Filter"), filter),
    el("div", {}, el("label", { for: "state" }, "Job state"), state),
    el("div", {}, el("label", { for: "campaign" }, "Campaign id"), campaign),
    el("button", { type: "submit" }, "Apply"),
    el("p", { id: "filter-help", class: "help" },
      "Terms FIELD OP VALUE joined by commas, OP one of = != < <= > >=, values in SI units (m, s, N), ",
      "for example impactor.velocity>=300,impactor.edge_distance<5e-6."));
  form.addEventListener("submit", (e) => {
    e.preventDefault();
    const p = new URLSearchParams();
    if (filter.value.trim()) p.set("filter", filter.value.trim());
    if (state.value) p.set("state", state.value);
    if (campaign.value.trim()) p.set("campaign", campaign.value.trim());
    location.hash = "#/results" + (p.toString() ? "?" + p.toString() : "");
  });
  return form;
}

function resultsTable(rows) {
  return table(
    [
      { label: "Job", numeric: true, cell: (r) => el("a", { href: "#/jobs/" + r.job_id }, String(r.job_id)), sort: (r) => r.job_id },
      { label: "Diameter", unit: "µm", numeric: true, cell: (r) => um(r["impactor.diameter"]), sort: (r) => r["impactor.diameter"] },
      { label: "d", unit: "µm", numeric: true, cell: (r) => um(r["impactor.edge_distance"]), sort: (r) => r["impactor.edge_distance"] },
      { label: "V0", unit: "m/s", numeric: true, cell: (r) => num(r["impactor.velocity"]), sort: (r) => r["impactor.velocity"] },
      { label: "Fine spacing", unit: "µm", numeric: true, cell: (r) => um(r["mesh.fine_spacing"]), sort: (r) => r["mesh.fine_spacing"] },
      { label: "Class", cell: (r) => el("span", { class: "class-name class-" + r.result.morphology.class }, r.result.morphology.class),
        sort: (r) => r.result.morphology.class },
      { label: "Peak force", unit: "N", numeric: true, cell: (r) => num(r.result.peak_force), sort: (r) => r.result.peak_force },
      { label: "Hertz peak", unit: "N", numeric: true, cell: (r) => num(r.result.hertz_peak_force), sort: (r) => r.result.hertz_peak_force },
      { label: "Contact time", unit: "ns", numeric: true, cell: (r) => ns(r.result.contact_time), sort: (r) => r.result.contact_time },
      { label: "Crack area", unit: "µm²", numeric: true, cell: (r) => num(r.result.crack_area * 1e12), sort: (r) => r.result.crack_area },
      { label: "Nodes", numeric: true, cell: (r) => String(r.result.nodes), sort: (r) => r.result.nodes },
      { label: "Wall time", unit: "s", numeric: true, cell: (r) => num(r.result.wall_time), sort: (r) => r.result.wall_time },
    ],
    rows,
    { sortable: true, caption: rows.length + " results", rowAttrs: (r) => ({ "data-job": r.job_id }) },
  );
}

function select(id, label, options, value) {
  const s = el("select", { id }, Object.entries(options).map(([k, v]) => el("option", { value: k, selected: k === value }, v[0] + " (" + v[1] + ")")));
  return [el("label", { for: id }, label), s];
}

function fieldChart(rows, charts) {
  const box = el("div", { class: "chart", id: "field-chart" });
  const { x: PARAMETERS, y: FIELDS } = chartChoices(rows);
  const [xl, xs] = select("chart-x", "x: parameter", PARAMETERS, "impactor.velocity");
  const [yl, ys] = select("chart-y", "y: result field", FIELDS, "peak_force");
  let chart = null;
  charts.push({ destroy: () => chart && chart.destroy() });
  function draw() {
    if (chart) chart.destroy();
    replace(box);  // the old chart's canvas goes with it
    const [xName, xUnit, xv] = PARAMETERS[xs.value];
    const [yName, yUnit, yv] = FIELDS[ys.value];
    const sorted = rows.filter((r) => Number.isFinite(xv(r)) && Number.isFinite(yv(r))).sort((a, b) => xv(a) - xv(b));
    const series = [{ label: yName + " (this engine)", points: sorted.map((r) => ({ x: xv(r), y: yv(r) })), line: false }];
    if (ys.value === "peak_force")
      series.push({ label: "Hertz peak force", points: sorted.map((r) => ({ x: xv(r), y: r.result.hertz_peak_force })), line: false, color: color(1) });
    chart = xyChart(box, { x: xName + " (" + xUnit + ")", y: yName + " (" + yUnit + ")", series });
  }
  xs.addEventListener("change", draw);
  ys.addEventListener("change", draw);
  return { node: el("div", {}, el("div", { class: "chart-controls" }, xl, xs, yl, ys), box), draw };
}

// Accuracy is the peak force's distance from Hertz's, |F / F_Hertz - 1|: the one measure every
// run has a theory for. Speed is the run's wall time. One series per fine spacing.
function paretoChart(rows, charts) {
  const box = el("div", { class: "chart", id: "pareto-chart" });
  const spacings = [...new Set(rows.map((r) => r["mesh.fine_spacing"]))].sort((a, b) => a - b);
  const series = spacings.map((h) => ({
    label: "fine spacing " + um(h) + " µm",
    line: false,
    points: rows.filter((r) => r["mesh.fine_spacing"] === h && r.result.hertz_peak_force > 0)
      .map((r) => ({ x: r.result.wall_time, y: 100 * Math.abs(r.result.peak_force / r.result.hertz_peak_force - 1) })),
  }));
  return { node: box, draw: () => charts.push(xyChart(box, { x: "wall time (s)", y: "|peak force / Hertz - 1| (%)", xType: "logarithmic", series })) };
}

export async function resultsPage() {
  const q = query();
  const charts = [];
  const parts = [el("h1", {}, "Results"), filterForm(q)];
  let rows = [];
  try {
    rows = (await getJson(apiQuery(q))).results;
  } catch (e) {
    if (e.status === 401) throw e;
    parts.push(errorBox(e));
    return { title: "Results", node: el("section", {}, ...parts) };
  }
  const exportButton = el("button", { type: "button", id: "export-csv",
    onclick: () => download(apiQuery(q, "csv"), "results.csv") }, "Export CSV");
  parts.push(el("p", {}, exportButton), el("div", { id: "results-table" }, resultsTable(rows)));
  let draws = [];
  if (rows.length) {
    const f = fieldChart(rows, charts), p = paretoChart(rows, charts);
    parts.push(el("h2", {}, "A result against a parameter"), f.node,
      el("h2", {}, "Speed against accuracy"),
      el("p", { class: "help" }, "Each point is a run: its wall time, and how far its peak force is from Hertz's."), p.node);
    draws = [f.draw, p.draw];
  }
  const node = el("section", {}, ...parts);
  // Charts are drawn once the page is in the document (Chart.js sizes to the parent).
  setTimeout(() => draws.forEach((d) => d()), 0);
  return { title: "Results", node, cleanup: () => charts.forEach((c) => c.destroy()) };
}
