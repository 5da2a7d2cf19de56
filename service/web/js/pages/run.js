// Run: one job's crack pictures, the force against time with Hertz's peak and contact time, the
// energy ledger over time, stage timings, the mesh and dt, and every artifact to download.
import { getJson, getText, blobUrl, download } from "../api.js";
import { el, replace, table } from "../dom.js";
import { duration, num, ns, parametersText, um, when } from "../format.js";
import { xyChart, barChart, parseCsv } from "../charts.js";
import { subscribe } from "../watch.js";
import { progressBar } from "./campaigns.js";

function facts(rows) {
  return el("dl", { class: "facts" }, rows.filter(Boolean).map(([k, v]) => [el("dt", {}, k), el("dd", {}, v)]));
}

function forceChart(box, csv, result, charts) {
  const rows = parseCsv(csv);
  const t = (r) => r.time_s * 1e9;
  const series = [
    { label: "force, smoothed", points: rows.map((r) => ({ x: t(r), y: r.force_smoothed_N })) },
    { label: "force, raw", points: rows.map((r) => ({ x: t(r), y: r.force_raw_N })), color: "#9ca3af" },
    { label: "Hertz", points: rows.map((r) => ({ x: t(r), y: r.hertz_force_N })), dash: true },
  ];
  const end = rows.reduce((m, r) => Math.max(m, t(r)), 0);  // no spread: force.csv has a row a step
  if (result.hertz_peak_force)
    series.push({
      label: "Hertz peak " + num(result.hertz_peak_force) + " N",
      points: [{ x: 0, y: result.hertz_peak_force }, { x: end, y: result.hertz_peak_force }],
      dash: true,
    });
  const top = rows.reduce((m, r) => Math.max(m, r.force_raw_N), result.hertz_peak_force || 0);
  if (result.hertz_contact_time)
    series.push({
      label: "Hertz contact time " + ns(result.hertz_contact_time) + " ns",
      points: [{ x: result.hertz_contact_time * 1e9, y: 0 }, { x: result.hertz_contact_time * 1e9, y: top }],
      dash: true,
    });
  if (result.contact_time)
    series.push({
      label: "contact time " + ns(result.contact_time) + " ns",
      points: [{ x: result.contact_time * 1e9, y: 0 }, { x: result.contact_time * 1e9, y: top }],
    });
  charts.push(xyChart(box, { x: "time (ns)", y: "contact force (N)", series, xMin: 0, xMax: end }));
}

function energyChart(box, csv, charts) {
  const rows = parseCsv(csv);
  const names = Object.keys(rows[0] || {}).filter((n) => n !== "time_s");
  const series = names.map((n) => ({
    label: n.replace(/_J$/, "").replace(/_/g, " "),
    points: rows.map((r) => ({ x: r.time_s * 1e9, y: r[n] * 1e9 })),
  }));
  series.push({
    label: "total",
    points: rows.map((r) => ({ x: r.time_s * 1e9, y: names.reduce((s, n) => s + r[n], 0) * 1e9 })),
    dash: true,
    color: "#111827",
  });
  const end = rows.reduce((m, r) => Math.max(m, r.time_s * 1e9), 0);
  charts.push(xyChart(box, { x: "time (ns)", y: "energy (nJ)", series, xMin: 0, xMax: end }));
}

function stageChart(box, stages, charts) {
  const names = Object.keys(stages);
  charts.push(barChart(box, { labels: names, values: names.map((n) => stages[n]), x: "wall time (s)" }));
}

function artifactList(job) {
  return table(
    [
      {
        label: "Artifact",
        cell: (a) =>
          el(
            "button",
            {
              type: "button",
              class: "link",
              "data-artifact": a.name,
              onclick: () => download("/api/v1/jobs/" + job.id + "/artifacts/" + a.name, a.name.split("/").pop()),
            },
            a.name,
          ),
      },
      { label: "Size", unit: "kB", numeric: true, cell: (a) => num(a.size / 1000) },
    ],
    job.artifacts,
    { caption: "Artifacts (download with the daemon's token)" },
  );
}

function pictureGallery(job, files) {
  const crack = files.filter((f) => f.includes("crack")).concat(files.filter((f) => !f.includes("crack")));
  return el(
    "div",
    { class: "gallery" },
    crack.map((f) => {
      const img = el("img", { alt: f.split("/").pop().replace(".png", "").replace(/_/g, " ") + " of job " + job.id });
      blobUrl("/api/v1/jobs/" + job.id + "/artifacts/" + f)
        .then((u) => (img.src = u))
        .catch(() => img.replaceWith(el("p", { class: "muted" }, "could not load " + f)));
      return el("figure", { "data-picture": f }, img, el("figcaption", {}, f.split("/").pop()));
    }),
  );
}

function attemptsTable(job) {
  return table(
    [
      { label: "Attempt", numeric: true, cell: (a) => a.number },
      { label: "State", cell: (a) => a.state },
      { label: "Mode", cell: (a) => a.mode || "" },
      { label: "Started", unit: "UTC", cell: (a) => when(a.started_at) },
      { label: "Ended", unit: "UTC", cell: (a) => when(a.ended_at) },
      { label: "Executor", cell: (a) => (a.executor || "") + " " + (a.handle || "") },
      { label: "Reason", cell: (a) => a.reason || "" },
    ],
    job.attempts,
    { caption: "Attempts" },
  );
}

// Draws `job` into `node`; `live()` is false once the page is left, and no chart is made after.
async function render(job, node, charts, live) {
  const id = job.id;
  charts.splice(0).forEach((c) => c.destroy());
  const r = job.result;
  const names = new Set(job.artifacts.map((a) => a.name));
  const parts = [
    el("p", { class: "crumbs" }, el("a", { href: "#/campaigns" }, "Campaigns"),
      job.campaigns.map((c) => [" / ", el("a", { href: "#/campaigns/" + c }, "campaign " + c)]), " / job " + id),
    el("h1", {}, "Job ", id, " ", el("span", { class: "state state-" + job.state }, job.state)),
    el("p", {}, parametersText(job.parameters)),
  ];
  if (!r) {
    parts.push(
      el("p", {}, progressBar(job.progress.fraction, "progress of job " + id), " step ", job.progress.step ?? "–",
        ", simulated ", ns(job.progress.simulated_time), " of ", ns(job.progress.end_time), " ns"),
    );
  } else {
    const m = r.morphology || {};
    parts.push(
      el("h2", {}, "Crack"),
      facts([
        ["class", el("span", { class: "class-name", "data-class": m.class }, m.class)],
        ["crack area", num(r.crack_area * 1e12) + " µm²"],
        ["broken facets", String(r.broken_facets)],
        m.chip && m.chip.exists ? ["chip W, H", um(m.chip.W) + " µm, " + um(m.chip.H) + " µm"] : null,
        m.cone && m.cone.exists ? ["cone angle", num(m.cone.angle_deg) + "°"] : null,
      ]),
    );
    const pictures = r.pictures && r.pictures.status === "written" ? r.pictures.files.filter((f) => names.has(f)) : [];
    parts.push(pictures.length ? pictureGallery(job, pictures)
      : el("p", { class: "muted" }, "Pictures: " + ((r.pictures && r.pictures.status) || "none") + "."));
    const forceBox = el("div", { class: "chart", id: "force-chart" });
    const energyBox = el("div", { class: "chart", id: "energy-chart" });
    const stageBox = el("div", { class: "chart short", id: "stage-chart" });
    parts.push(
      el("h2", {}, "Contact force"),
      facts([
        ["peak force", num(r.peak_force) + " N (Hertz " + num(r.hertz_peak_force) + " N, ratio " + num(r.peak_force / r.hertz_peak_force) + ")"],
        ["contact time", ns(r.contact_time) + " ns (Hertz " + ns(r.hertz_contact_time) + " ns)"],
        ["rebound velocity", num(r.rebound_velocity) + " m/s"],
      ]),
      forceBox,
      el("h2", {}, "Energy ledger"),
      facts([["relative error at the end", num(r.energy.relative_error)]]),
      energyBox,
      el("h2", {}, "Stage timings"),
      stageBox,
      el("h2", {}, "Mesh and time step"),
      facts([
        ["nodes, tets", r.nodes + ", " + r.tets],
        ["fine spacing", um(r.resolution && r.resolution.fine_spacing) + " µm"],
        ["fine radius", um(r.mesh_fine_radius) + " µm"],
        ["dt", ns(r.dt) + " ns (" + num(r.dt / r.dt_limit) + " of the bound " + ns(r.dt_limit) + " ns)"],
        ["scheme, steps", r.scheme + ", " + r.steps],
        ["threads", String(r.threads)],
        ["wall time", duration(r.wall_time) + " (set-up " + duration(r.setup_time) + ")"],
        ["speed", num(r.node_steps_per_second) + " node-steps/s"],
        ["state hash", el("code", {}, r.state_hash)],
      ]),
    );
    replace(node, ...parts, el("h2", {}, "Attempts"), attemptsTable(job), el("h2", {}, "Artifacts"), artifactList(job));
    const [force, energy] = await Promise.all([
      names.has("force.csv") ? getText("/api/v1/jobs/" + id + "/artifacts/force.csv") : null,
      names.has("energy.csv") ? getText("/api/v1/jobs/" + id + "/artifacts/energy.csv") : null,
    ]);
    if (!live()) return job;
    if (force) forceChart(forceBox, force, r, charts);
    if (energy) energyChart(energyBox, energy, charts);
    stageChart(stageBox, r.stage_seconds || {}, charts);
    return job;
  }
  replace(node, ...parts, el("h2", {}, "Attempts"), attemptsTable(job), el("h2", {}, "Artifacts"), artifactList(job));
  return job;
}

// What a redraw follows: progress, state, and whether the pictures have been drawn yet.
const signature = (job) =>
  [job.updated_at, job.state, job.result && job.result.pictures ? job.result.pictures.status : ""].join("/");
const settled = (job) => job.result && !(job.result.pictures && job.result.pictures.status === "pending");

export async function runPage(id) {
  const node = el("section", { "data-job": id });
  const charts = [];
  let disposed = false, busy = false, again = false;
  const live = () => !disposed;
  let job = await render(await getJson("/api/v1/jobs/" + id), node, charts, live);
  // A running job, or one whose pictures are still to come, redraws when its row moved on; one
  // redraw at a time, and the newest state wins.
  async function update() {
    if (busy) return void (again = true);
    busy = true;
    try {
      const fresh = await getJson("/api/v1/jobs/" + id);
      if (!disposed && signature(fresh) !== signature(job)) job = await render(fresh, node, charts, live);
    } catch (_) {
      // the next event tries again
    } finally {
      busy = false;
      if (again && !disposed) {
        again = false;
        update();
      }
    }
  }
  const unsubscribe = subscribe(() => {
    if (!settled(job)) update();
  });
  return {
    title: "Job " + id,
    node,
    cleanup: () => {
      disposed = true;
      unsubscribe();
      charts.splice(0).forEach((c) => c.destroy());
    },
  };
}
