// The study's described cells (data/study-table2.json), loaded once.
import { getJson } from "./api.js";

let cells = null;

export async function studyCells() {
  if (!cells) cells = getJson("/assets/data/study-table2.json").then((d) => d.cells);
  return cells;
}

const close = (a, b) => Math.abs(a - b) <= 1e-6 * Math.max(Math.abs(a), Math.abs(b));

// The study's cell for a point (diameter and edge distance in m, velocity in m/s), if it describes one.
export function studyCell(all, diameter, edgeDistance, velocity) {
  return (
    all.find(
      (c) =>
        close(c.diameter_um * 1e-6, diameter) &&
        close(c.edge_distance_um * 1e-6, edgeDistance) &&
        close(c.velocity, velocity),
    ) || null
  );
}

// Whether a run's morphology agrees with the study's words for that cell.
export function agrees(cell, morphology) {
  if (!cell || !morphology) return null;
  const flags = morphology.flags || {};
  return cell.agree.includes(morphology.class) && cell.needs_flags.every((f) => flags[f]);
}
