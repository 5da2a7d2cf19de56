// Campaign: its jobs (state, attempts, progress, wall time), live; and for a Table 2-shaped
// campaign (jobs that span edge distance and velocity) the grid of morphology classes, one grid per
// impactor diameter, with crack thumbnails and the study's words where it describes the cell.
import { getJson, blobUrl } from "../api.js";
import { el, replace, replaceKeepingFocus, table, errorBox } from "../dom.js";
import { duration, num, parametersText, um } from "../format.js";
import { subscribe } from "../watch.js";
import { studyCells, studyCell, agrees } from "../study.js";
import { progressBar, countsText, picturesText } from "./campaigns.js";

export const CLASSES = ["none", "surface", "ring", "cone", "chip"];
const TERMINAL = new Set(["COMPLETE", "CANCELED", "EXECUTOR_ERROR", "SYSTEM_ERROR"]);

async function allJobs(id) {
  let jobs = [], after = 0;
  for (;;) {
    const page = await getJson("/api/v1/jobs?campaign=" + id + "&limit=1000&after=" + after);
    jobs = jobs.concat(page.jobs);
    if (page.next_after === null) return jobs;
    after = page.next_after;
  }
}

// A finished job's recorded wall time; a running one's as of its last progress write, both times
// the daemon's (the browser's clock may differ from it).
function wallTime(job) {
  if (job.wall_time !== null) return job.wall_time;
  if (job.state === "RUNNING" && job.last_started_at) return Math.max(0, job.updated_at - job.last_started_at);
  return null;
}

function jobsTable(jobs, sortState) {
  return table(
    [
      { label: "Job", numeric: true, cell: (j) => el("a", { href: "#/jobs/" + j.id }, String(j.id)), sort: (j) => j.id },
      { label: "Parameters", cell: (j) => parametersText(j.parameters), sort: (j) => JSON.stringify(j.parameters) },
      { label: "State", cell: (j) => el("span", { class: "state state-" + j.state }, j.state), sort: (j) => j.state },
      { label: "Attempts", numeric: true, cell: (j) => j.attempts_made + " of " + j.max_attempts, sort: (j) => j.attempts_made },
      {
        label: "Progress",
        cell: (j) => progressBar(TERMINAL.has(j.state) ? 1 : j.progress.fraction, "progress of job " + j.id),
        sort: (j) => j.progress.fraction,
      },
      { label: "Wall time", numeric: true, cell: (j) => duration(wallTime(j)), sort: (j) => wallTime(j) },
      { label: "Reason", cell: (j) => j.reason || "" },
    ],
    jobs,
    { sortable: true, sortState, caption: "Jobs", rowAttrs: (j) => ({ "data-job": j.id, "data-state": j.state }) },
  );
}

function distinct(values) {
  return [...new Set(values.filter((v) => v !== null && v !== undefined))].sort((a, b) => a - b);
}

// The grid of one diameter: rows edge distance d, columns V0.
function grid(diameter, jobs, results, study) {
  const mine = jobs.filter((j) => j.point["impactor.diameter"] === diameter);
  const ds = distinct(mine.map((j) => j.point["impactor.edge_distance"]));
  const vs = distinct(mine.map((j) => j.point["impactor.velocity"]));
  const head = el(
    "tr",
    {},
    el("th", { scope: "col" }, "d (µm) \\ V0 (m/s)"),
    vs.map((v) => el("th", { scope: "col" }, num(v))),
  );
  const rows = ds.map((d) =>
    el(
      "tr",
      {},
      el("th", { scope: "row" }, um(d)),
      vs.map((v) => {
        const job = mine.find((j) => j.point["impactor.edge_distance"] === d && j.point["impactor.velocity"] === v);
        return gridCell(job, job ? results.get(job.id) : null, studyCell(study, diameter, d, v));
      }),
    ),
  );
  return el(
    "figure",
    { class: "grid-figure", "data-diameter": diameter },
    el("figcaption", {}, "Impactor diameter " + um(diameter) + " µm: crack class by edge distance d and impact velocity V0"),
    el("div", { class: "table-wrap" }, el("table", { class: "grid" }, el("thead", {}, head), el("tbody", {}, rows))),
  );
}

function gridCell(job, result, study) {
  if (!job) return el("td", { class: "cell empty" }, "");
  const morphology = result ? result.result.morphology : null;
  const cls = morphology ? morphology.class : null;
  const flags = morphology ? Object.entries(morphology.flags || {}).filter(([, on]) => on).map(([f]) => f) : [];
  const thumb = el("img", { class: "thumb", alt: "" });
  const pictures = result && result.result.pictures ? result.result.pictures.files || [] : [];
  const top = pictures.find((p) => p.endsWith("crack_top.png")) || pictures.find((p) => p.includes("crack"));
  if (top) {
    thumb.alt = "crack of job " + job.id + " seen from above";
    blobUrl("/api/v1/jobs/" + job.id + "/artifacts/" + top).then((u) => (thumb.src = u)).catch(() => thumb.remove());
  }
  const agree = study ? agrees(study, morphology) : null;
  return el(
    "td",
    { class: "cell class-" + (cls || "pending"), "data-job": job.id, "data-class": cls || "" },
    el(
      "a",
      { href: "#/jobs/" + job.id, "aria-label": "job " + job.id + ": " + (cls || job.state.toLowerCase()) },
      el("span", { class: "cell-class" }, cls || job.state.toLowerCase()),
      flags.length ? el("span", { class: "cell-flags" }, "+ " + flags.join(", ")) : null,
      top ? thumb : null,
    ),
    study
      ? el(
          "p",
          { class: "study" + (agree === null ? "" : agree ? " agree" : " disagree"), "data-agree": agree === null ? "" : String(agree) },
          el("span", { class: "study-label" }, "Study: "),
          "“" + study.words + "”",
          agree === null ? null : el("span", { class: "verdict" }, agree ? " (agrees)" : " (differs)"),
        )
      : null,
  );
}

function legend() {
  return el(
    "ul",
    { class: "legend", "aria-label": "crack classes" },
    CLASSES.map((c) => el("li", {}, el("span", { class: "swatch class-" + c }), c)),
  );
}

export async function campaignPage(id) {
  const [summary, study] = await Promise.all([getJson("/api/v1/campaigns/" + id), studyCells()]);
  const header = el("div", {});
  const gridBox = el("div", { id: "grids" });
  const jobsBox = el("div", { id: "jobs" });
  const sortState = { column: -1, descending: false };
  let latest = summary, busy = false, again = false, disposed = false;
  let byJob = null, resultsFor = null;  // the results, and the (completions, pictures) they were read at

  // Redraws from `latest`; an event during a redraw asks for one more with the newest summary.
  // The results (whole result documents) are read again only when a job completed or a picture
  // landed, not on every progress line.
  async function refresh() {
    if (busy) return void (again = true);
    busy = true;
    try {
      const campaign = latest;
      const resultsKey = campaign.counts.COMPLETE + "/" + campaign.pictures_pending;
      const [jobs, results] = await Promise.all([
        allJobs(id),
        resultsKey === resultsFor ? null : getJson("/api/v1/results?campaign=" + id + "&limit=100000"),
      ]);
      if (disposed) return;
      if (results) {
        byJob = new Map(results.results.map((r) => [r.job_id, r]));
        resultsFor = resultsKey;
      }
      replace(
        header,
        el("p", { id: "campaign-progress" }, countsText(campaign.counts), " · ",
          progressBar(campaign.progress, "progress of the campaign"),
          campaign.pictures_pending ? " · " + picturesText(campaign) : null),
      );
      replaceKeepingFocus(jobsBox, jobsTable(jobs, sortState));
      const spansGrid =
        distinct(jobs.map((j) => j.point["impactor.edge_distance"])).length > 1 &&
        distinct(jobs.map((j) => j.point["impactor.velocity"])).length > 1;
      if (spansGrid) {
        replaceKeepingFocus(
          gridBox,
          el("h2", {}, "Crack morphology (Table 2 layout)"),
          legend(),
          distinct(jobs.map((j) => j.point["impactor.diameter"])).map((d) => grid(d, jobs, byJob, study)),
        );
      } else replace(gridBox);
    } catch (e) {
      if (!disposed) replace(header, errorBox(e));
    } finally {
      busy = false;
      if (again && !disposed) {
        again = false;
        refresh();
      }
    }
  }

  await refresh();
  let shown = JSON.stringify(summary);
  const unsubscribe = subscribe(async (event) => {
    // Events carry the newest 100 campaigns; an older one is asked for by itself.
    let campaign = event.campaigns.find((c) => String(c.id) === String(id));
    if (!campaign) campaign = await getJson("/api/v1/campaigns/" + id).catch(() => null);
    if (disposed || !campaign || JSON.stringify(campaign) === shown) return;
    shown = JSON.stringify(campaign);
    latest = campaign;
    refresh();
  });
  return {
    title: summary.name,
    node: el(
      "section",
      { "data-campaign": id },
      el("p", { class: "crumbs" }, el("a", { href: "#/campaigns" }, "Campaigns"), " / ", summary.name),
      el("h1", {}, "Campaign ", el("span", { class: "campaign-name" }, summary.name), " (" + id + ")"),
      header,
      gridBox,
      el("h2", {}, "Jobs"),
      jobsBox,
      el("p", {}, el("a", { href: "#/results?campaign=" + id }, "Results of this campaign")),
    ),
    cleanup: () => {
      disposed = true;
      unsubscribe();
    },
  };
}
