// Building the page from data without innerHTML: text is always set as text, so a campaign's name
// or a job's reason can never become markup.

// el("a", {href: "#/x", class: "c"}, "text", childNode, ...): attributes starting with "on" are
// listeners; null and false children are skipped.
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attrs || {})) {
    if (value === null || value === undefined || value === false) continue;
    if (name.startsWith("on") && typeof value === "function") node.addEventListener(name.slice(2), value);
    else if (name === "dataset") Object.assign(node.dataset, value);
    else node.setAttribute(name, value === true ? "" : String(value));
  }
  append(node, children);
  return node;
}

function append(node, children) {
  for (const child of children.flat(Infinity)) {
    if (child === null || child === undefined || child === false) continue;
    node.appendChild(child instanceof Node ? child : document.createTextNode(String(child)));
  }
}

// Replaces the children of `node`.
export function replace(node, ...children) {
  node.replaceChildren();
  append(node, children);
  return node;
}

// replace(), for live redraws: the control that had the focus (a sort button, a link) has it again
// afterwards, so a keyboard user is not thrown back to the page's start by each update.
export function replaceKeepingFocus(node, ...children) {
  const active = document.activeElement;
  const key = active && node.contains(active) ? active.dataset.focus || active.getAttribute("href") : null;
  replace(node, ...children);
  if (!key) return node;
  const again = [...node.querySelectorAll("[data-focus], [href]")].find(
    (e) => (e.dataset.focus || e.getAttribute("href")) === key,
  );
  if (again) again.focus();
  return node;
}

// A table: `columns` are {label, unit, cell(row) -> node or text, sort(row) -> value, numeric}.
// With `sortable`, header buttons sort by that column (keyboard reachable); a click again reverses.
// `sortState` ({column, descending}), when given, is kept across redraws of a live table.
export function table(columns, rows, { sortable = false, caption = null, rowAttrs = null, sortState = null } = {}) {
  const state = sortState || { column: -1, descending: false };
  const tbody = el("tbody");
  const headerCells = columns.map((c, i) => {
    const label = c.unit ? [c.label, el("span", { class: "unit" }, " (" + c.unit + ")")] : [c.label];
    if (!sortable || !c.sort) return el("th", { scope: "col", class: c.numeric ? "num" : null }, ...label);
    const button = el("button", { type: "button", class: "sort", "data-focus": "sort-" + i, onclick: () => sortBy(i) }, ...label);
    return el("th", { scope: "col", class: c.numeric ? "num" : null, "aria-sort": "none" }, button);
  });
  function render(list) {
    replace(
      tbody,
      list.map((row) =>
        el(
          "tr",
          rowAttrs ? rowAttrs(row) : {},
          columns.map((c) => el("td", { class: c.numeric ? "num" : null }, c.cell(row))),
        ),
      ),
    );
  }
  function sortBy(i, toggle = true) {
    if (toggle) state.descending = state.column === i ? !state.descending : false;
    state.column = i;
    const key = columns[i].sort;
    const sorted = rows.slice().sort((a, b) => {
      const x = key(a), y = key(b);
      const order = x === y ? 0 : x === null || x === undefined ? 1 : y === null || y === undefined ? -1 : x < y ? -1 : 1;
      return state.descending ? -order : order;
    });
    headerCells.forEach((th, j) =>
      th.setAttribute("aria-sort", j === i ? (state.descending ? "descending" : "ascending") : "none"),
    );
    render(sorted);
  }
  if (state.column >= 0 && columns[state.column] && columns[state.column].sort) sortBy(state.column, false);
  else render(rows);
  return el(
    "div",
    { class: "table-wrap" },
    el("table", {}, caption ? el("caption", {}, caption) : null, el("thead", {}, el("tr", {}, headerCells)), tbody),
  );
}

// A message box for errors (role=alert, so screen readers announce it).
export function errorBox(error) {
  const field = error && error.field ? el("code", { class: "pointer" }, error.field) : null;
  return el(
    "div",
    { class: "error", role: "alert" },
    el("strong", {}, (error && error.code) || "error"),
    field ? [" at ", field] : null,
    ": ",
    (error && error.message) || String(error),
  );
}
