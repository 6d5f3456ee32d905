"""One self-contained HTML page that replays a trace: the arena to scale, the robot with its cone and
trail, play / pause / speed / scrub, and a timeline of battery, beta and delta with the phases.

No server and no network: the trace travels inside the page as base64 typed arrays, the drawing is
plain canvas JavaScript. `?autoplay=1` starts playing at once (the browser test uses it); the page
writes its state to `#test-status` and any JavaScript error to `#errors`.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

import numpy as np

from baldwin.store.files import write_atomically
from baldwin.simulate.trace import Trace
from baldwin.sim.registry import world

PACK_COLOURS = ["#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"]
BOT_COLOURS = {"YELLOW": "#e6b800", "RED": "#d62728", "GREEN": "#2ca02c"}


def _b64(array: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(array).tobytes()).decode("ascii")


def _f4(values: np.ndarray) -> str:
    """Learner signals as float32: a critic that diverged beyond float32's range shows as +-inf."""
    with np.errstate(over="ignore"):
        return _b64(values.astype("<f4"))


def page_data(trace: Trace) -> dict:
    cfg = trace.scenario
    kind = world(cfg)
    kinds = trace.summary["target_kinds"]
    return {
        "scenario": cfg.scenario,
        "seed": trace.seed,
        "ticksPerSecond": cfg.time.ticks_per_second,
        "lifetimeTicks": cfg.time.lifetime_ticks,
        "phaseStarts": list(cfg.time.phase_starts),
        "phases": list(cfg.time.phases),
        "rewarded": kind.rewarded(cfg),
        "arena": [cfg.arena.width_m, cfg.arena.length_m],
        "bodyRadius": cfg.physics.body_radius_m,
        "targetRadius": kind.drawn_target_radius_m(cfg),
        "range": cfg.sensor.range_m,
        "cone": cfg.sensor.cone_half_angle_deg,
        "capacity": cfg.battery.capacity_units,
        "actions": list(kind.action_names),
        "colours": list(kind.target_names),
        "targets": [{"x": float(x), "y": float(y), "label": kinds[int(k)],
                     "colour": BOT_COLOURS.get(kinds[int(k)], PACK_COLOURS[int(k) % len(PACK_COLOURS)])}
                    for x, y, k in zip(trace.targets["x"], trace.targets["y"], trace.targets["kind"])],
        "pose": _b64(np.column_stack([trace.ticks[k] for k in ("x", "y", "heading", "battery")]).astype("<f4")),
        "phase": _b64(trace.ticks["phase"].astype("i1")),
        "action": _b64(trace.ticks["action"].astype("i1")),
        "target": _b64(trace.ticks["target"].astype("i1")),
        "active": _b64(trace.ticks["active"].astype("<u4")),
        "decisionTick": _b64(trace.decisions["tick"].astype("<i4")),
        "beta": _f4(trace.decisions["beta"]),
        "delta": _f4(trace.decisions["delta"]),
        "value": _f4(trace.decisions["value"]),
        "summary": {k: v for k, v in trace.summary.items() if k != "target_kinds"},
        **_scene_data(trace.scene),
    }


def _scene_data(scene: dict[str, np.ndarray]) -> dict:
    """Walls as [x0, y0, x1, y1] lists; discs (x, y, radius per disc, one frame or one per tick) and
    wandering targets' positions (x, y per target, per tick) as base64 float32."""
    discs = scene.get("scene_discs", np.zeros((1, 0, 3), dtype=np.float32))
    tracked = scene.get("scene_targets")
    return {"walls": scene.get("scene_walls", np.zeros((0, 4))).round(4).tolist(),
            "nDiscs": int(discs.shape[1]), "discFrames": int(discs.shape[0]), "discs": _b64(discs.astype("<f4")),
            "targetTrack": None if tracked is None else _b64(tracked.astype("<f4"))}


def write_page(trace: Trace, path: Path, title: str | None = None) -> Path:
    path = Path(path)
    title = title or f"Scenario {trace.scenario.scenario.upper()}, seed {trace.seed}: a lifetime"
    data = json.dumps(page_data(trace)).replace("<", "\\u003c")  # no "</script>" from a phase name ends the script
    page = TEMPLATE.replace("__TITLE__", html.escape(title)).replace("__DATA__", data)
    return write_atomically(path, page)


TEMPLATE = r"""<!doctype html>
<html><head><meta charset="utf-8"><title>__TITLE__</title>
<style>
body { font-family: system-ui, sans-serif; margin: 1em; color: #222; }
#wrap { display: flex; gap: 1.5em; flex-wrap: wrap; align-items: flex-start; }
canvas { border: 1px solid #ccc; background: #fff; }
#controls { margin: 0.6em 0; display: flex; gap: 0.6em; align-items: center; flex-wrap: wrap; }
#scrub { width: 520px; }
#state { font-family: ui-monospace, monospace; font-size: 0.9em; white-space: pre; line-height: 1.5; }
#errors { color: #b00; font-weight: bold; white-space: pre-wrap; }
#test-status { display: none; }
.legend span { display: inline-block; margin-right: 1em; font-size: 0.85em; }
</style></head>
<body>
<h2>__TITLE__</h2>
<div id="errors"></div>
<div id="controls">
  <button id="play">play</button>
  <label>speed <select id="speed">
    <option value="20">20 ticks/s</option><option value="100">100 ticks/s</option>
    <option value="500" selected>500 ticks/s</option><option value="2000">2,000 ticks/s</option>
    <option value="10000">10,000 ticks/s</option></select></label>
  <input id="scrub" type="range" min="0" value="0" step="1">
  <span id="clock"></span>
</div>
<div id="wrap">
  <canvas id="arena" width="560" height="560"></canvas>
  <div><div id="state"></div><div class="legend" id="legend"></div></div>
</div>
<canvas id="timeline" width="1100" height="260"></canvas>
<pre id="test-status"></pre>
<script>
"use strict";
const errors = [];
function reportError(msg) {
  errors.push(String(msg));
  document.getElementById("errors").textContent = errors.join("\n");
  const status = document.getElementById("test-status");
  const known = status.textContent ? JSON.parse(status.textContent) : {};
  status.textContent = JSON.stringify(Object.assign(known, {errors: errors}));
}
window.addEventListener("error", e => reportError("JavaScript error: " + e.message));
window.addEventListener("unhandledrejection", e => reportError("unhandled rejection: " + e.reason));

const D = __DATA__;
function decode(b64, Type) {
  const bytes = Uint8Array.from(atob(b64), c => c.charCodeAt(0));
  return new Type(bytes.buffer);
}
const pose = decode(D.pose, Float32Array), phase = decode(D.phase, Int8Array);
const action = decode(D.action, Int8Array), target = decode(D.target, Int8Array);
const active = decode(D.active, Uint32Array), dTick = decode(D.decisionTick, Int32Array);
const beta = decode(D.beta, Float32Array), delta = decode(D.delta, Float32Array), value = decode(D.value, Float32Array);
const discs = decode(D.discs, Float32Array), track = D.targetTrack === null ? null : decode(D.targetTrack, Float32Array);
const N = phase.length - 1;  // ticks lived; frame t is the state after tick t (frame 0: the start)

const arena = document.getElementById("arena"), ax = arena.getContext("2d");
const timeline = document.getElementById("timeline"), tx = timeline.getContext("2d");
const scrub = document.getElementById("scrub"); scrub.max = N;
const [W, L] = D.arena, margin = 14;
const scale = Math.min((arena.width - 2 * margin) / W, (arena.height - 2 * margin) / L);
const toX = x => arena.width / 2 + x * scale, toY = y => arena.height / 2 - y * scale;

let frame = 0, playing = false, last = null, startFrame = 0;
function decisionAt(t) {  // index of the last decision at or before tick t
  let lo = 0, hi = dTick.length - 1, found = -1;
  while (lo <= hi) { const mid = (lo + hi) >> 1; if (dTick[mid] <= t) { found = mid; lo = mid + 1; } else hi = mid - 1; }
  return found;
}

function drawArena() {
  const f = frame, x = pose[4 * f], y = pose[4 * f + 1], h = pose[4 * f + 2];
  ax.clearRect(0, 0, arena.width, arena.height);
  ax.lineWidth = 3; ax.strokeStyle = "#333";
  ax.strokeRect(toX(-W / 2), toY(L / 2), W * scale, L * scale);
  // the +-cone of the range-and-bearing sensor, up to its range, inside the walls
  const c = D.cone * Math.PI / 180;
  ax.save(); ax.beginPath(); ax.rect(toX(-W / 2), toY(L / 2), W * scale, L * scale); ax.clip();
  ax.beginPath(); ax.moveTo(toX(x), toY(y));
  ax.arc(toX(x), toY(y), D.range * scale, -(h + c), -(h - c), false); ax.closePath();
  ax.fillStyle = "rgba(31,119,180,0.10)"; ax.fill(); ax.restore();
  // obstacles: the walls, and the discs where they stand this tick
  ax.lineWidth = 4; ax.strokeStyle = "#555"; ax.lineCap = "round";
  D.walls.forEach(([x0, y0, x1, y1]) => { ax.beginPath(); ax.moveTo(toX(x0), toY(y0)); ax.lineTo(toX(x1), toY(y1)); ax.stroke(); });
  const df = D.discFrames > 1 ? Math.min(f, D.discFrames - 1) : 0;
  for (let i = 0; i < D.nDiscs; i++) {
    const o = 3 * (df * D.nDiscs + i);
    ax.beginPath(); ax.arc(toX(discs[o]), toY(discs[o + 1]), discs[o + 2] * scale, 0, 2 * Math.PI);
    ax.fillStyle = "#999"; ax.fill();
  }
  // targets: filled when active, outlined while waiting to reactivate; wandering ones where they are
  D.targets.forEach((t, k) => {
    const on = (active[f] >>> k) & 1;
    const tx = track ? track[2 * (f * D.targets.length + k)] : t.x, ty = track ? track[2 * (f * D.targets.length + k) + 1] : t.y;
    ax.beginPath(); ax.arc(toX(tx), toY(ty), Math.max(3, D.targetRadius * scale), 0, 2 * Math.PI);
    ax.lineWidth = 2; ax.strokeStyle = t.colour;
    ax.fillStyle = on ? t.colour : "rgba(255,255,255,0.9)";
    ax.globalAlpha = on ? 0.9 : 0.5; ax.fill(); ax.stroke(); ax.globalAlpha = 1;
  });
  // a fading trail of the last 400 ticks
  const from = Math.max(0, f - 400);
  for (let i = from + 1; i <= f; i++) {
    ax.strokeStyle = "rgba(31,119,180," + (0.05 + 0.6 * (i - from) / (f - from + 1)).toFixed(3) + ")";
    ax.lineWidth = 2; ax.beginPath();
    ax.moveTo(toX(pose[4 * (i - 1)]), toY(pose[4 * (i - 1) + 1])); ax.lineTo(toX(pose[4 * i]), toY(pose[4 * i + 1])); ax.stroke();
  }
  // the robot and its heading
  ax.beginPath(); ax.arc(toX(x), toY(y), D.bodyRadius * scale, 0, 2 * Math.PI);
  ax.fillStyle = "#1f77b4"; ax.fill();
  ax.beginPath(); ax.moveTo(toX(x), toY(y));
  ax.lineTo(toX(x + 2 * D.bodyRadius * Math.cos(h)), toY(y + 2 * D.bodyRadius * Math.sin(h)));
  ax.lineWidth = 3; ax.strokeStyle = "#08306b"; ax.stroke();
}

// the timeline: static layers drawn once, the cursor on top
const TL = {left: 60, right: 10, top: 10, bands: [["battery", 0.42], ["beta", 0.29], ["delta", 0.29]]};
const staticLayer = document.createElement("canvas"); staticLayer.width = timeline.width; staticLayer.height = timeline.height;
const tickToX = t => TL.left + (timeline.width - TL.left - TL.right) * t / D.lifetimeTicks;
function drawStatic() {
  const g = staticLayer.getContext("2d"), H = timeline.height - TL.top - 20;
  g.fillStyle = "#fff"; g.fillRect(0, 0, staticLayer.width, staticLayer.height);
  D.phases.forEach((p, i) => {
    g.fillStyle = i % 2 ? "#f2f2f2" : "#e4ecf7";
    const start = D.phaseStarts[i], end = i + 1 < D.phaseStarts.length ? D.phaseStarts[i + 1] : D.lifetimeTicks;
    g.fillRect(tickToX(start), TL.top, tickToX(end) - tickToX(start), H);
    g.fillStyle = "#555"; g.font = "11px sans-serif";
    g.fillText(p + (D.rewarded.length ? " (" + D.rewarded[i].toLowerCase() + ")" : ""), tickToX(start) + 4, TL.top + 12);
  });
  let y0 = TL.top;
  for (const [name, share] of TL.bands) {
    const h = H * share;
    let series, lo, hi, ticks;
    if (name === "battery") {
      series = Array.from({length: N + 1}, (_, t) => pose[4 * t + 3]); ticks = null; lo = 0; hi = D.capacity;
    } else {
      series = Array.from(name === "beta" ? beta : delta).map(v => (Number.isFinite(v) ? v : 0)); ticks = dTick;
      lo = Math.min(...series, 0); hi = Math.max(...series, 1e-9);
      if (name === "delta") { const m = Math.max(Math.abs(lo), Math.abs(hi)); lo = -m; hi = m; }
    }
    g.fillStyle = "#333"; g.font = "11px sans-serif"; g.fillText(name === "battery" ? "battery" : name === "beta" ? "β" : "δ", 8, y0 + h / 2);
    g.strokeStyle = name === "battery" ? "#2ca02c" : name === "beta" ? "#9467bd" : "#d62728"; g.lineWidth = 1; g.beginPath();
    const yOf = v => y0 + h - 2 - (h - 4) * (v - lo) / (hi - lo || 1);
    const step = Math.max(1, Math.floor(series.length / 2000));
    for (let i = 0; i < series.length; i += step) {
      const t = ticks ? ticks[i] : i;
      if (i === 0) g.moveTo(tickToX(t), yOf(series[i])); else g.lineTo(tickToX(t), yOf(series[i]));
    }
    g.stroke();
    g.strokeStyle = "#ccc"; g.beginPath(); g.moveTo(TL.left, y0 + h); g.lineTo(timeline.width - TL.right, y0 + h); g.stroke();
    y0 += h;
  }
  g.fillStyle = "#333";
  g.textAlign = "center";
  for (const s of [...D.phaseStarts, D.lifetimeTicks]) g.fillText((s / D.ticksPerSecond / 3600).toFixed(1) + " h", Math.min(tickToX(s), timeline.width - 20), timeline.height - 5);
  g.textAlign = "start";
}
let cursorX = 0;
function drawTimeline() {
  tx.drawImage(staticLayer, 0, 0);
  cursorX = tickToX(frame);
  tx.strokeStyle = "#000"; tx.lineWidth = 2; tx.beginPath(); tx.moveTo(cursorX, TL.top); tx.lineTo(cursorX, timeline.height - 20); tx.stroke();
}

function drawState() {
  const f = frame, i = decisionAt(f), a = action[Math.min(f + 1, N)];
  const act = a >= 0 ? D.actions[a] + (D.colours.length && target[Math.min(f + 1, N)] >= 0 ? " " + D.colours[target[Math.min(f + 1, N)]] : "") : "-";
  const seconds = f / D.ticksPerSecond;
  document.getElementById("clock").textContent = "tick " + f + " / " + N + "  (" + (seconds / 60).toFixed(1) + " min)";
  document.getElementById("state").textContent =
    "phase      " + (phase[f] + 1) + " " + D.phases[phase[f]] + (D.rewarded.length ? " (rewarded " + D.rewarded[phase[f]].toLowerCase() + ")" : "") + "\n" +
    "battery    " + pose[4 * f + 3].toFixed(2) + " / " + D.capacity + "\n" +
    "action     " + act + "\n" +
    "β          " + (i >= 0 ? beta[i].toFixed(3) : "-") + "\n" +
    "V(s)       " + (i >= 0 ? value[i].toFixed(3) : "-") + "\n" +
    "δ          " + (i >= 0 && Number.isFinite(delta[i]) ? delta[i].toFixed(3) : "-") + "\n" +
    "decisions  " + (i + 1) + "\n" +
    "lifetime   " + N + " ticks, " + (D.summary.died ? "battery ran out" : D.summary.non_finite ? "non-finite weights" : "survived");
  scrub.value = f;
}
function render() { drawArena(); drawTimeline(); drawState(); publish(); }

let moved = 0;
function publish() {
  const f = frame;
  moved = Math.max(moved, Math.hypot(pose[4 * f] - pose[0], pose[4 * f + 1] - pose[1]));
  document.getElementById("test-status").textContent = JSON.stringify(
    {frame: f, frames: N, playing: playing, robotMovedM: moved, cursorX: cursorX, startCursorX: tickToX(0), errors: errors});
}

// autoplay (the browser test) steps on timers, which headless Chromium's virtual time runs reliably;
// interactive playback follows the display's animation frames
const autoplay = new URLSearchParams(location.search).get("autoplay") === "1";
const schedule = autoplay ? (fn => setTimeout(() => fn(performance.now()), 16)) : (fn => requestAnimationFrame(fn));
function loop(now) {
  if (!playing) return;
  if (last === null) last = now;
  const speed = Number(document.getElementById("speed").value);
  frame = Math.min(N, Math.max(frame + 1, startFrame + Math.floor((now - last) / 1000 * speed)));
  render();
  if (frame >= N) { playing = false; document.getElementById("play").textContent = "play"; return; }
  schedule(loop);
}
function play() { playing = true; last = null; startFrame = frame >= N ? 0 : frame; document.getElementById("play").textContent = "pause"; schedule(loop); }
function pause() { playing = false; document.getElementById("play").textContent = "play"; }
document.getElementById("play").addEventListener("click", () => (playing ? pause() : play()));
document.getElementById("speed").addEventListener("change", () => { if (playing) { startFrame = frame; last = null; } });
scrub.addEventListener("input", () => { frame = Number(scrub.value); startFrame = frame; last = null; render(); });
timeline.addEventListener("click", e => {
  const r = timeline.getBoundingClientRect(), t = Math.round((e.clientX - r.left - TL.left) / (timeline.width - TL.left - TL.right) * D.lifetimeTicks);
  frame = Math.max(0, Math.min(N, t)); startFrame = frame; last = null; render();
});
document.getElementById("legend").innerHTML = D.targets.map(t => t.label).filter((v, i, a) => a.indexOf(v) === i)
  .map(l => '<span style="color:' + D.targets.find(t => t.label === l).colour + '">&#9679; ' + l + "</span>").join("") +
  '<span style="color:#1f77b4">&#9679; robot, its ±' + D.cone + "° cone and trail</span>";

drawStatic();
render();
if (autoplay) {
  document.getElementById("speed").value = "10000";
  play();
}
</script>
</body></html>
"""
