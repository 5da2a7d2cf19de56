// Submit: paste or upload a campaign's JSON, check it with a dry run (the expanded jobs, nothing
// queued), then submit. Errors show the JSON pointer of the field at fault, as the CLI does.
import { postJson, ApiError } from "../api.js";
import { el, replace, table, errorBox } from "../dom.js";
import { parametersText } from "../format.js";

let draft = "";  // kept while the user moves between pages

// 128 random bits as hex. crypto.randomUUID() exists only in secure contexts (HTTPS or localhost),
// and a daemon bound off loopback is plain http; getRandomValues works everywhere.
function randomKey() {
  const bytes = crypto.getRandomValues(new Uint8Array(16));
  return [...bytes].map((b) => b.toString(16).padStart(2, "0")).join("");
}

function parseLocally(text) {
  try {
    JSON.parse(text);
    return null;
  } catch (e) {
    return { code: "malformed_json", field: "/", message: "the text is not valid JSON: " + e.message };
  }
}

export async function submitPage() {
  const text = el("textarea", { id: "campaign-json", rows: 18, spellcheck: "false", "aria-describedby": "campaign-help" });
  text.value = draft;
  text.addEventListener("input", () => (draft = text.value));
  const file = el("input", { id: "campaign-file", type: "file", accept: ".json,application/json" });
  file.addEventListener("change", async () => {
    if (!file.files.length) return;
    text.value = draft = await file.files[0].text();
  });
  const outcome = el("div", { id: "submit-outcome", "aria-live": "polite" });
  const keys = new Map();  // text -> Idempotency-Key: a resubmission of the same text is a replay, not a copy

  async function send(dryRun) {
    const body = text.value;
    const local = parseLocally(body);
    if (local) return replace(outcome, errorBox(local));
    replace(outcome, el("p", { class: "muted" }, dryRun ? "Checking…" : "Submitting…"));
    try {
      if (dryRun) {
        const { body: plan } = await postJson("/api/v1/campaigns?dry_run=true", body);
        replace(
          outcome,
          el("p", { class: "ok", id: "dry-run-summary" },
            "Valid. Campaign “", plan.name, "” would queue ", String(plan.jobs_new), " job(s) and reuse ",
            String(plan.jobs_reused), " (", String(plan.points), " grid points). Nothing was queued."),
          table(
            [
              { label: "Key", cell: (j) => el("code", {}, j.key.slice(0, 12)) },
              { label: "Group", numeric: true, cell: (j) => j.group },
              { label: "Parameters", cell: (j) => parametersText(j.parameters) },
              {
                label: "Job",
                cell: (j) =>
                  !j.existing_job
                    ? "new"
                    : [j.runs_again ? "runs again: " : "reuses ",
                       el("a", { href: "#/jobs/" + j.existing_job }, "job " + j.existing_job),
                       " (" + j.existing_state + ")"],
              },
            ],
            plan.jobs,
            { caption: "The jobs this campaign expands to" },
          ),
        );
      } else {
        if (!keys.has(body)) keys.set(body, randomKey());
        const { body: done } = await postJson("/api/v1/campaigns", body, { "Idempotency-Key": keys.get(body) });
        draft = "";
        location.hash = "#/campaigns/" + done.campaign.id;
      }
    } catch (e) {
      if (e instanceof ApiError && e.status === 401) return;
      replace(outcome, errorBox(e));
    }
  }

  const form = el(
    "form",
    { class: "submit-form", "aria-label": "Submit a campaign" },
    el("label", { for: "campaign-json" }, "Campaign JSON"),
    el("p", { id: "campaign-help", class: "help" },
      "A base scene and groups of overrides, grids or cases (schemas/campaign.schema.json; campaigns/ has examples). ",
      "Lengths in m, times in s, velocities in m/s."),
    text,
    el("label", { for: "campaign-file" }, "or load a file"),
    file,
    el("div", { class: "buttons" },
      el("button", { type: "button", id: "dry-run", onclick: () => send(true) }, "Check (dry run)"),
      el("button", { type: "submit", id: "submit" }, "Submit")),
  );
  form.addEventListener("submit", (e) => {
    e.preventDefault();
    send(false);
  });
  return { title: "Submit", node: el("section", {}, el("h1", {}, "Submit a campaign"), form, outcome) };
}
