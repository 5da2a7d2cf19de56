// The dashboard's entry: a hash router (#/campaigns, #/campaigns/ID, #/jobs/ID, #/results,
// #/submit), the token form, and the live-connection indicator.
import { onUnauthorized, setToken, token, getJson, ApiError } from "./api.js";
import { el, replace, errorBox } from "./dom.js";
import { startWatching } from "./watch.js";
import { campaignsPage } from "./pages/campaigns.js";
import { campaignPage } from "./pages/campaign.js";
import { runPage } from "./pages/run.js";
import { resultsPage } from "./pages/results.js";
import { submitPage } from "./pages/submit.js";

const main = document.getElementById("main");
const live = document.getElementById("live");
let cleanup = null;  // what the current page undoes when it is left (subscriptions, charts)

const routes = [
  [/^#\/campaigns\/(\d+)$/, (m) => campaignPage(m[1]), "campaigns"],
  [/^#\/jobs\/(\d+)$/, (m) => runPage(m[1]), "campaigns"],
  [/^#\/results$/, () => resultsPage(), "results"],
  [/^#\/submit$/, () => submitPage(), "submit"],
  [/^(#\/campaigns)?$/, () => campaignsPage(), "campaigns"],
];

let routed = 0;  // the newest navigation: a page that finishes loading after a newer one is dropped

async function route() {
  const mine = ++routed;
  if (cleanup) cleanup();
  cleanup = null;
  const hash = location.hash.split("?")[0];
  const found = routes.find(([pattern]) => pattern.test(hash));
  document.querySelectorAll("[data-nav]").forEach((a) => {
    if (found && a.dataset.nav === found[2]) a.setAttribute("aria-current", "page");
    else a.removeAttribute("aria-current");
  });
  if (!found) {
    replace(main, el("h1", {}, "Not found"), el("p", {}, "No page at ", el("code", {}, location.hash), "."));
    return;
  }
  replace(main, el("p", { class: "muted" }, "Loading…"));
  try {
    const page = await found[1](hash.match(found[0]));
    if (mine !== routed) {
      if (page.cleanup) page.cleanup();
      return;
    }
    replace(main, page.node);
    cleanup = page.cleanup || null;
    document.title = page.title + " · PDS-FEM";
  } catch (e) {
    if (mine !== routed) return;
    if (e instanceof ApiError && e.status === 401) return;  // the token form is showing
    replace(main, el("h1", {}, "Could not load this page"), errorBox(e));
  }
}

// The token form: shown when the daemon answers 401 (it is bound off loopback and has a token).
function askForToken() {
  if (document.querySelector(".token-form")) return;  // already asking: keep its message
  if (cleanup) cleanup();
  cleanup = null;
  const input = el("input", { id: "token", type: "password", autocomplete: "current-password", required: true });
  const message = el("div", { role: "status" });
  const form = el(
    "form",
    { class: "token-form", "aria-labelledby": "token-title" },
    el("h1", { id: "token-title" }, "This daemon needs its token"),
    el(
      "p",
      {},
      "The daemon listens beyond this machine, so every request carries its token (its --token-file or ",
      "PDSFEM_TOKEN). The token is kept in this tab only.",
    ),
    el("label", { for: "token" }, "Token"),
    input,
    el("button", { type: "submit" }, "Sign in"),
    message,
  );
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    const previous = token();
    setToken(input.value.trim());
    try {
      await getJson("/api/v1/campaigns?limit=1");
      startWatching(showLive);
      route();
    } catch (e) {
      setToken(previous);
      replace(message, errorBox(e.status === 401 ? { code: "unauthorized", message: "that token is not the daemon's" } : e));
    }
  });
  replace(main, form);
  live.textContent = "token needed";
  input.focus();
}

function showLive(text) {
  live.textContent = text;
  live.dataset.state = text;
}

onUnauthorized(askForToken);
window.addEventListener("hashchange", route);
startWatching(showLive);
route();
