// The simulator page: controls -> POST /api/frame -> three canvases + ledger; hover -> GET /api/probe.
"use strict";
const $ = (id) => document.getElementById(id);
let presets = {};
let frame = null;      // the last frame drawn: {frame, size}
let requestSeq = 0;    // a newer request supersedes an older one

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

function params() {
  return {
    preset: $("preset").value, model: $("model").value, selftest: $("selftest").value,
    depth: Number($("depth").value), size: Number($("size").value),
    krf: Number($("krf").value), alpha: Number($("alpha").value),
    magnify: Number($("magnify").value), cx: Number($("cx").value), cy: Number($("cy").value),
    view: $("bounce").checked ? "bounce" : "full",
  };
}

function draw(canvasId, url, size) {
  return new Promise((resolve) => {
    const img = new Image();
    img.onload = () => {
      const c = $(canvasId);
      c.width = size; c.height = size;
      c.getContext("2d").drawImage(img, 0, 0);
      resolve();
    };
    img.src = url;
  });
}

async function update() {
  showSliders();
  const seq = ++requestSeq;
  $("status").textContent = "rendering…";
  const res = await fetch("/api/frame", {method: "POST", body: JSON.stringify(params()),
                                         headers: {"Content-Type": "application/json"}});
  if (seq !== requestSeq) return;
  const body = await res.json();
  if (!res.ok) { $("status").textContent = "error: " + body.error; return; }
  await Promise.all([draw("numeric", body.numeric.png, body.size), draw("symbolic", body.symbolic.png, body.size),
                     draw("difference", body.difference.png, body.size)]);
  if (seq !== requestSeq) return;
  frame = {frame: body.frame, size: body.size};
  $("t-numeric").textContent = body.numeric.ms.toFixed(1) + " ms";
  $("t-symbolic").textContent = body.symbolic.ms.toFixed(1) + " ms";
  $("interior").textContent = body.ledger.interior_max.toExponential(3);
  $("flips").textContent = body.ledger.flips + " of " + body.ledger.pixels;
  $("status").textContent = "";
  document.body.dataset.frame = String(body.frame);  // lets a test wait for a new frame
}

function chamber(c) {
  const lights = [c.light0 ? "L0 lit" : "L0 blocked", c.light1 ? "L1 lit" : "L1 blocked"].join(", ");
  return `${c.surface} (code ${c.code}; ${lights}${c.checker ? "; checker " + c.checker : ""})`;
}

let probeTimer = null;
function onHover(event) {
  if (!frame) return;
  const rect = event.target.getBoundingClientRect();
  const i = Math.min(frame.size - 1, Math.floor((event.clientX - rect.left) / rect.width * frame.size));
  const j = Math.min(frame.size - 1, Math.floor((event.clientY - rect.top) / rect.height * frame.size));
  clearTimeout(probeTimer);
  probeTimer = setTimeout(async () => {
    const res = await fetch(`/api/probe?frame=${frame.frame}&i=${i}&j=${j}`);
    const p = await res.json();
    if (!res.ok) { $("probe").textContent = "probe: " + p.error; return; }
    const rgb = (v) => "(" + v.map((x) => x.toFixed(6)).join(", ") + ")";
    $("probe").textContent =
      `pixel (${p.i}, ${p.j}) → world (x, y) = (${p.x.toFixed(5)}, ${p.y.toFixed(5)})\n` +
      `primary chamber:   ${chamber(p.primary)}\n` +
      `reflected chamber: ${chamber(p.reflected)}\n` +
      `numeric  RGB ${rgb(p.rgb.numeric)}\n` +
      `symbolic RGB ${rgb(p.rgb.symbolic)}`;
  }, 30);
}

async function main() {
  presets = await (await fetch("/api/presets")).json();
  setControls(presets.chapter4);
  $("preset").addEventListener("change", () => { setControls(presets[$("preset").value]); update(); });
  for (const id of ["model", "size", "selftest", "magnify", "cx", "cy", "depth", "bounce", "krf", "alpha"]) {
    $(id).addEventListener("change", update);
  }
  for (const id of ["krf", "alpha"]) $(id).addEventListener("input", showSliders);
  for (const id of ["numeric", "symbolic", "difference"]) $(id).addEventListener("mousemove", onHover);
  await update();
}
main();
