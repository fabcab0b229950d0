// The simulator page: controls -> POST /api/frame -> three canvases + ledger; hover -> GET /api/probe.
// Every failure ends in a message in #status (never a stuck "rendering…"); body.dataset.state is
// "rendering", "ready" or "error" and body.dataset.frame the id of the frame on screen (tests wait on both).
"use strict";
const $ = (id) => document.getElementById(id);
const NUMBER_FIELDS = ["magnify", "cx", "cy"];
const PROBE_HINT = "hover the canvases — the probe shows pixel → world (x, y), the primary chamber, " +
  "the reflected chamber, and both RGB triples.";
let presets = {};
let frame = null;      // the frame on screen: {frame, size, view}
let requestSeq = 0;    // a newer request supersedes an older one
let probeSeq = 0;

class Problem extends Error {
  constructor(message, parameter) { super(message); this.parameter = parameter || null; }
}

function setControls(scene) {
  $("model").value = scene.model;
  $("selftest").value = scene.selftest;
  $("depth").value = String(scene.depth);
  $("krf").value = scene.krf;
  $("alpha").value = scene.alpha;
  $("magnify").value = scene.magnify;
  $("cx").value = scene.center[0];
  $("cy").value = scene.center[1];
  showSliders();
}

function showSliders() {
  $("krf-out").textContent = Number($("krf").value).toFixed(2);
  $("alpha-out").textContent = Number($("alpha").value).toFixed(2);
}

// An emptied (or unparsable) number field is an error, not Number("") = 0.
function numberField(id) {
  const input = $(id);
  if (input.validity.badInput) throw new Problem(`${id}: is not a number`, id);
  if (input.value.trim() === "") throw new Problem(`${id}: is empty — enter a number`, id);
  return Number(input.value);
}

function params() {
  const numbers = Object.fromEntries(NUMBER_FIELDS.map((id) => [id, numberField(id)]));
  return {
    preset: $("preset").value, model: $("model").value, selftest: $("selftest").value,
    assembly: $("assembly").value, depth: Number($("depth").value), size: Number($("size").value),
    krf: Number($("krf").value), alpha: Number($("alpha").value), ...numbers,
    view: $("bounce").checked ? "bounce" : "full",
    filter: $("filter").checked ? "box" : "none",
  };
}

function setStatus(text, state) {
  $("status").textContent = text;
  $("status").className = state;
  document.body.dataset.state = state;
}

function showError(err) {
  for (const el of document.querySelectorAll("[aria-invalid]")) el.removeAttribute("aria-invalid");
  const field = err.parameter === "center" ? "cx" : err.parameter;
  if (field && $(field) && $(field).closest("#controls")) $(field).setAttribute("aria-invalid", "true");
  setStatus("error: " + err.message, "error");
}

// fetch + JSON, or a Problem carrying the server's own message (or what went wrong on the way).
async function getJSON(url, options) {
  let res;
  try {
    res = await fetch(url, options);
  } catch (err) {
    throw new Problem(`server: unreachable (${err.message})`, "server");
  }
  const text = await res.text();
  let body = null;
  try { body = JSON.parse(text); } catch (err) { body = null; }
  if (res.ok && body !== null) return body;
  if (body && body.error) throw new Problem(body.error, body.parameter);
  throw new Problem(`server: HTTP ${res.status} ${res.statusText} ${text.slice(0, 200)}`, "server");
}

function draw(canvasId, url, size) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => {
      const c = $(canvasId);
      c.width = size; c.height = size;
      c.getContext("2d").drawImage(img, 0, 0);
      resolve();
    };
    img.onerror = () => reject(new Problem(`${canvasId}: the server's image could not be decoded`, canvasId));
    img.src = url;
  });
}

async function update() {
  showSliders();
  const seq = ++requestSeq;
  try {
    const request = params();
    setStatus("rendering…", "rendering");
    const body = await getJSON("/api/frame", {method: "POST", body: JSON.stringify(request),
                                              headers: {"Content-Type": "application/json"}});
    if (seq !== requestSeq) return;
    await Promise.all(["numeric", "symbolic", "difference"].map((id) => draw(id, body[id].png, body.size)));
    if (seq !== requestSeq) return;
    showFrame(body);
  } catch (err) {
    if (seq === requestSeq) showError(err);
  }
}

const exponent = (x) => (x === null ? "NaN" : x.toExponential(3));

function showFrame(body) {
  frame = {frame: body.frame, size: body.size, view: body.view};
  clearProbe();
  for (const el of document.querySelectorAll("[aria-invalid]")) el.removeAttribute("aria-invalid");
  $("t-numeric").textContent = body.numeric.ms.toFixed(1) + " ms";
  $("t-symbolic").textContent = body.symbolic.ms.toFixed(1) + " ms";
  $("interior").textContent = exponent(body.ledger.interior_max);
  $("flips").textContent = body.ledger.flips + " of " + body.ledger.pixels;
  const nans = body.symbolic.nan_pixels + body.numeric.nan_pixels;
  $("nan-note").textContent = nans ? `NaN pixels: symbolic ${body.symbolic.nan_pixels}, ` +
    `numeric ${body.numeric.nan_pixels} (painted magenta, never hidden)` : "";
  const bounce = body.view === "bounce";
  $("gain").textContent = bounce ? `gain ×${body.gain}` : "";
  const what = bounce ? ` — bounce term I(depth) − I(depth 0), shown at gain ×${body.gain}` : "";
  $("cap-numeric").textContent = "NUMERIC — ray casting; bounce by runtime reflection" + what;
  const box = body.filter === "box" ? ", box filter" : "";
  $("cap-symbolic").textContent = `SYMBOLIC (${body.assembly}${box}) — the composed expression; ` +
    "reflection is substitution" + what;
  showDifferenceScale(body.difference);
  setStatus("", "ready");
  document.body.dataset.frame = String(body.frame);
}

// The colour bar and the caption are built from what the server painted: they cannot disagree with it.
function showDifferenceScale(diff) {
  const s = diff.scale;
  $("colourbar-gradient").style.background = `linear-gradient(to right, ${s.colours.join(", ")})`;
  const ticks = $("colourbar-ticks");
  ticks.replaceChildren();
  for (let e = s.log10_min; e <= s.log10_max; e += 4) {
    const tick = document.createElement("span");
    tick.style.left = `${(e - s.log10_min) / (s.log10_max - s.log10_min) * 100}%`;
    tick.textContent = e === s.log10_min ? `≤1e${e}` : e === s.log10_max ? "≥1" : `1e${e}`;
    ticks.append(tick);
  }
  const cap = $("cap-difference");
  const legend = document.createElement("span");
  legend.className = "legend";
  s.classes.forEach((c, k) => {
    const swatch = document.createElement("span");
    swatch.className = "swatch";
    swatch.style.background = c.colour;
    legend.append(swatch, `${c.name} = ${c.label} (${diff.painted[c.key]} px)${k + 1 < s.classes.length ? ", " : ""}`);
  });
  cap.replaceChildren(`|Δ radiance| of the full render (largest of R, G, B), log colour scale ` +
    `1e${s.log10_min} … 1 as on the bar; off the scale:`, legend);
}

function chamber(c) {
  const lights = [c.light0 ? "L0 lit" : "L0 blocked", c.light1 ? "L1 lit" : "L1 blocked"].join(", ");
  return `${c.surface} (code ${c.code}; ${lights}${c.checker ? "; checker " + c.checker : ""})`;
}

function clearProbe() {
  ++probeSeq;  // a probe still on its way belongs to the old frame
  $("probe").textContent = PROBE_HINT;
  for (const m of document.querySelectorAll(".marker")) m.hidden = true;
}

function placeMarkers(i, j, size) {
  for (const m of document.querySelectorAll(".marker")) {
    m.style.left = `${(i + 0.5) / size * 100}%`;
    m.style.top = `${(j + 0.5) / size * 100}%`;
    m.hidden = false;
  }
}

function showProbe(p) {
  const rgb = (v) => "(" + v.map((x) => (x === null ? "NaN" : x.toFixed(6))).join(", ") + ")";
  const differ = (a, b) => (a.code !== b.code ? `   ≠ numeric: ${chamber(b)}` : "");
  const term = frame.view === "bounce" ? " (bounce term, before the gain)" : "";
  $("probe").textContent =
    `pixel (${p.i}, ${p.j}) → world (x, y) = (${p.x.toFixed(5)}, ${p.y.toFixed(5)})\n` +
    `primary chamber:   ${chamber(p.primary)}${differ(p.primary, p.primary_numeric)}\n` +
    `reflected chamber: ${chamber(p.reflected)}${differ(p.reflected, p.reflected_numeric)}\n` +
    `numeric  RGB ${rgb(p.rgb.numeric)}${term}\n` +
    `symbolic RGB ${rgb(p.rgb.symbolic)}${term}`;
}

let probeTimer = null;
function onHover(event) {
  if (!frame) return;
  const shown = frame;
  const rect = event.currentTarget.getBoundingClientRect();
  const cell = (offset, extent) => Math.max(0, Math.min(shown.size - 1, Math.floor(offset / extent * shown.size)));
  const i = cell(event.clientX - rect.left, rect.width), j = cell(event.clientY - rect.top, rect.height);
  clearTimeout(probeTimer);
  probeTimer = setTimeout(async () => {
    const seq = ++probeSeq;
    try {
      const p = await getJSON(`/api/probe?frame=${shown.frame}&i=${i}&j=${j}`);
      if (seq !== probeSeq || frame !== shown) return;
      showProbe(p);
      placeMarkers(i, j, shown.size);
    } catch (err) {
      if (seq === probeSeq && frame === shown) $("probe").textContent = "probe: " + err.message;
    }
  }, 30);
}

async function main() {
  clearProbe();
  for (const id of ["model", "size", "selftest", "assembly", "depth", "bounce", "filter", "krf", "alpha",
                    ...NUMBER_FIELDS]) {
    $(id).addEventListener("change", update);
  }
  for (const id of ["krf", "alpha"]) $(id).addEventListener("input", showSliders);
  for (const id of ["numeric", "symbolic", "difference"]) $(id).addEventListener("mousemove", onHover);
  try {
    presets = await getJSON("/api/presets");
  } catch (err) {
    showError(err);
    return;
  }
  $("preset").addEventListener("change", () => { setControls(presets[$("preset").value]); update(); });
  setControls(presets.chapter4);
  await update();
}
main();
