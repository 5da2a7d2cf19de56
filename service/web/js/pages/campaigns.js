// Campaigns: every campaign with its live progress (from the watch endpoint).
import { el, replace, replaceKeepingFocus, table } from "../dom.js";
import { pct, when } from "../format.js";
import { subscribe } from "../watch.js";

// A progress bar with its text (a <progress> element, so it is announced and labelled).
export function progressBar(fraction, label) {
  return el(
    "span",
    { class: "progress" },
    el("progress", { max: 1, value: fraction, "aria-label": label }),
    el("span", { class: "progress-text" }, pct(fraction)),
  );
}

export function countsText(counts) {
  const shown = Object.entries(counts || {}).filter(([, n]) => n > 0);
  return shown.map(([state, n]) => n + " " + state.toLowerCase()).join(", ") || "no jobs";
}

export function picturesText(campaign) {
  return campaign.pictures_pending ? campaign.pictures_pending + " run(s) waiting for pictures" : "";
}

export async function campaignsPage() {
  const sortState = { column: -1, descending: false };
  const body = el("div", { id: "campaign-list" }, el("p", { class: "muted" }, "Waiting for the daemon…"));
  const unsubscribe = subscribe((event) => {
    const campaigns = event.campaigns;
    if (!campaigns.length) {
      replace(body, el("p", {}, "No campaigns yet. ", el("a", { href: "#/submit" }, "Submit one"), "."));
      return;
    }
    replaceKeepingFocus(
      body,
      table(
        [
          { label: "Campaign", cell: (c) => el("a", { href: "#/campaigns/" + c.id }, c.name), sort: (c) => c.name },
          { label: "Id", numeric: true, cell: (c) => c.id, sort: (c) => c.id },
          { label: "Jobs", numeric: true, cell: (c) => c.jobs, sort: (c) => c.jobs },
          {
            label: "Progress",
            cell: (c) => progressBar(c.progress, "progress of campaign " + c.name),
            sort: (c) => c.progress,
          },
          { label: "States", cell: (c) => [countsText(c.counts), c.pictures_pending ? el("br") : null, picturesText(c)] },
          { label: "Submitted", unit: "UTC", cell: (c) => when(c.created_at), sort: (c) => c.created_at },
        ],
        campaigns,
        { sortable: true, sortState, caption: "Campaigns, newest first", rowAttrs: (c) => ({ "data-campaign": c.id }) },
      ),
    );
  });
  return {
    title: "Campaigns",
    node: el("section", {}, el("h1", {}, "Campaigns"), body),
    cleanup: unsubscribe,
  };
}
