// Chart.js (Debian's libjs-chart.js, embedded in the daemon) with the house style: every axis has
// a title with its unit, and charts render without animation (they redraw on live updates).

const COLORS = ["#1f5fa8", "#c2410c", "#15803d", "#7c3aed", "#b91c1c", "#0e7490", "#a16207", "#4b5563"];
export const color = (i) => COLORS[i % COLORS.length];

function axis(title, type = "linear") {
  return { type, title: { display: true, text: title }, ticks: { maxTicksLimit: 8 } };
}

// A chart in a <canvas> inside `container`; returns the Chart (destroy it when the page goes).
// series: [{label, points: [{x, y}], line: true|false, dash: bool}]
// xMin/xMax pin the x axis to the data (Chart.js would round it out to a tick).
export function xyChart(container, { x, y, xType = "linear", yType = "linear", series, legend = true, xMin, xMax }) {
  const canvas = document.createElement("canvas");
  canvas.setAttribute("role", "img");
  canvas.setAttribute("aria-label", y + " against " + x);
  container.appendChild(canvas);
  return new window.Chart(canvas, {
    type: "scatter",
    data: {
      datasets: series.map((s, i) => ({
        label: s.label,
        data: s.points,
        showLine: s.line !== false,
        borderColor: s.color || color(i),
        backgroundColor: s.color || color(i),
        borderDash: s.dash ? [6, 4] : [],
        pointRadius: s.line === false ? 4 : 0,
        borderWidth: 1.5,
      })),
    },
    options: {
      animation: false,
      maintainAspectRatio: false,
      parsing: false,
      plugins: { legend: { display: legend, position: "bottom" } },
      scales: { x: Object.assign(axis(x, xType), { min: xMin, max: xMax }), y: axis(y, yType) },
    },
  });
}

// A horizontal bar chart of named values (stage timings).
export function barChart(container, { labels, values, x }) {
  const canvas = document.createElement("canvas");
  canvas.setAttribute("role", "img");
  canvas.setAttribute("aria-label", x + " by " + labels.join(", "));
  container.appendChild(canvas);
  return new window.Chart(canvas, {
    type: "bar",
    data: { labels, datasets: [{ label: x, data: values, backgroundColor: color(0) }] },
    options: {
      indexAxis: "y",
      animation: false,
      maintainAspectRatio: false,
      plugins: { legend: { display: false } },
      scales: { x: axis(x), y: { type: "category" } },
    },
  });
}

// Rows of a CSV with a header line, as objects of numbers.
export function parseCsv(text) {
  const lines = text.trim().split("\n");
  const names = lines.shift().split(",");
  return lines.map((line) => {
    const cells = line.split(",");
    const row = {};
    names.forEach((n, i) => (row[n] = Number(cells[i])));
    return row;
  });
}
