// Live updates: one long-held request at a time to GET /api/v1/events, which the daemon answers
// when the store changes (or after `wait` seconds). Each answer carries the campaigns' summaries
// and a generation to send back, so no change is missed between two requests. Pages subscribe and
// refresh what they show; nothing polls jobs one by one.
import { ApiError, getJson } from "./api.js";

const listeners = new Set();
let latest = null;
let running = false;
let status = () => {};

export function subscribe(listener) {
  listeners.add(listener);
  if (latest) listener(latest);
  return () => listeners.delete(listener);
}

// `report(text)` shows the connection's state to the user.
export function startWatching(report) {
  status = report;
  if (running) return;
  running = true;
  loop();
}

async function loop() {
  let generation = 0, failures = 0;
  while (running) {
    try {
      const event = await getJson("/api/v1/events?since=" + generation + "&wait=20");
      failures = 0;
      status("live");
      if (event.generation !== generation || !latest) {
        generation = event.generation;
        latest = event;
        listeners.forEach((l) => l(event));
      }
    } catch (e) {
      if (e instanceof ApiError && e.status === 401) {
        status("token needed");
        running = false;
        return;  // restarted once a token is entered
      }
      failures += 1;
      status("reconnecting");
      generation = 0;  // the daemon may have restarted: its generations start again
      await new Promise((r) => setTimeout(r, Math.min(10000, 500 * 2 ** failures)));
    }
  }
}
