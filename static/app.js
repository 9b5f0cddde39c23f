// Landing page: one card per lab, from GET /api/labs (title, lecture section, summary).
"use strict";

function el(tag, cls, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}

function card(lab) {
  const a = el("a", "card");
  a.href = lab.page || `/labs/${encodeURIComponent(lab.id)}/`;
  a.dataset.lab = lab.id;
  a.appendChild(el("h2", "", lab.title));
  a.appendChild(el("p", "section", lab.section));
  a.appendChild(el("p", "summary", lab.summary));
  const nParams = (lab.params || []).length, nPlots = (lab.plots || []).length;
  a.appendChild(el("p", "meta", `${nParams} sliders · ${nPlots} live plots`));
  return a;
}

async function main() {
  const box = document.getElementById("labs");
  try {
    const r = await fetch("/api/labs");
    if (!r.ok) throw new Error(`GET /api/labs answered ${r.status}`);
    const labs = await r.json();
    box.replaceChildren(...labs.map(card));
  } catch (err) {
    box.replaceChildren(el("p", "error", `Could not load the labs: ${err.message}`));
  }
}

main();
