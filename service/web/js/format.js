// Numbers with their units. The API speaks SI (m, s, N, J); people read µm, ns, m/s.

export function num(x, digits = 3) {
  if (x === null || x === undefined || Number.isNaN(x)) return "–";
  if (x === 0) return "0";
  const a = Math.abs(x);
  if (a >= 1e5 || a < 1e-3) return x.toExponential(digits - 1);
  return Number(x.toPrecision(digits)).toString();
}

export const um = (m) => (m === null || m === undefined ? "–" : num(m * 1e6));
export const ns = (s) => (s === null || s === undefined ? "–" : num(s * 1e9));
export const pct = (f) => (f === null || f === undefined ? "–" : Math.round(f * 100) + "%");

// Seconds as "12 s", "3 min 5 s", "2 h 4 min".
export function duration(s) {
  if (s === null || s === undefined || !Number.isFinite(s)) return "–";
  if (s < 60) return num(s, 3) + " s";
  if (s < 3600) return Math.floor(s / 60) + " min " + Math.round(s % 60) + " s";
  return Math.floor(s / 3600) + " h " + Math.round((s % 3600) / 60) + " min";
}

export function when(epochSeconds) {
  if (!epochSeconds) return "–";
  return new Date(epochSeconds * 1000).toISOString().replace("T", " ").slice(0, 19) + " UTC";
}

// The parameters a job sets, as "impactor.velocity = 300 m/s, ...".
export const PARAMETER_UNITS = {
  "impactor.velocity": ["m/s", 1],
  "impactor.diameter": ["µm", 1e6],
  "impactor.edge_distance": ["µm", 1e6],
  "mesh.fine_spacing": ["µm", 1e6],
  "mesh.coarse_spacing": ["µm", 1e6],
  "mesh.fine_radius": ["µm", 1e6],
  "time.end_time": ["ns", 1e9],
  "impactor.density": ["kg/m^3", 1],
};

export function parameterText(name, value) {
  const unit = PARAMETER_UNITS[name];
  if (unit && typeof value === "number") return name + " = " + num(value * unit[1]) + " " + unit[0];
  return name + " = " + (typeof value === "object" ? JSON.stringify(value) : String(value));
}

export function parametersText(parameters) {
  const entries = Object.entries(parameters || {});
  return entries.length ? entries.map(([k, v]) => parameterText(k, v)).join(", ") : "(the base scene)";
}
