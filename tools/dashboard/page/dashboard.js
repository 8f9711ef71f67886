// kuupvo-dashboard's page: everything comes from the dashboard's own server (no network beyond it), over one
// Server-Sent Events stream (/api/events) plus the trajectory, history and preview it points to.
"use strict";

const $ = (id) => document.getElementById(id);
const track = { generation: -1, points: [], fetching: false };
let latest = null;
let shownPreview = 0;
let previewsLoaded = 0;
let history = [];

function fixed(value, digits) {
  return value === null || value === undefined || Number.isNaN(value) ? "–" : Number(value).toFixed(digits);
}

function setText(id, text) {
  $(id).textContent = text;
}

function showState(state) {
  latest = state;
  document.body.dataset.poses = state.poses;
  const status = state.status;
  const pose = state.pose;
  const ages = state.age_s;
  const stale = [];
  for (const [channel, label] of [["pose", "VO_POSE"], ["status", "VO_STATUS"]]) {
    if (ages[channel] === null) stale.push(`no ${label} yet`);
    else if (ages[channel] > state.stale_after_s) stale.push(`${label} ${fixed(ages[channel], 0)} s old`);
  }
  const staleness = $("staleness");
  staleness.classList.toggle("hidden", stale.length === 0);
  staleness.textContent = stale.length ? `stale: ${stale.join(", ")} (kuupvod stopped, or LCM quiet?)` : "";
  document.body.dataset.stale = stale.length ? "yes" : "no";

  const badge = $("state");
  const stateName = stale.length && ages.pose !== null ? "stale" : status ? status.state : pose ? pose.state : "waiting";
  badge.textContent = stateName;
  badge.className = "badge " + stateName.replace(" ", "-");

  if (pose) {
    setText("sequence", pose.sequence);
    setText("resets", pose.reset_counter);
  }
  setText("pose-count", state.poses);
  if (status) {
    setText("inliers", `${status.inliers} / ${status.features}`);
    setText("keyframes", `${status.keyframes} (last: ${status.last_keyframe_rule || "–"})`);
    const sigma = status.scale_relative_sigma === null ? "" : ` ±${fixed(status.scale_relative_sigma * 100, 1)} %`;
    setText("scale", status.scale_source === "none" ? "unknown (VO units)"
      : `${fixed(status.metres_per_vo_unit, 4)} m/unit${sigma}, ${status.scale_source}` +
        (status.scale_is_metric ? ", metric" : ", not yet metric"));
    setText("frames", `${status.captured} / ${status.processed} / ${status.dropped}`);
    setText("overruns", `${status.overruns} (${fixed(status.budget_ms, 1)} ms)`);
    setText("total-ms", `${fixed(status.total_ms, 1)} ms, shedding ${status.load_shedding_level}`);
    setText("latency", `${fixed(status.latency_mean_ms, 1)} / ${fixed(status.latency_max_ms, 1)} ms`);
    setText("process", `${fixed(status.cpu_percent, 0)} %, ${fixed(status.rss_bytes / 1048576, 0)} MiB`);
    setText("previews", `${status.previews_published} / ${status.previews_dropped}`);
    setText("message", status.message);
    setText("track-units", status.scale_is_metric ? "[m]" : "[VO units]");
  }
  const slip = state.slip;
  setText("slip", !slip ? "–" : !slip.known ? "unknown (wheels still)" :
    `${fixed(slip.ratio * 100, 0)} %${slip.slipping ? " SLIPPING" : ""}`);

  if (state.preview.number !== shownPreview && state.preview.number > 0) {
    shownPreview = state.preview.number;
    $("preview").src = `/api/preview.jpg?n=${shownPreview}`;
    setText("preview-info", `${state.preview.width}×${state.preview.height}, ${fixed(ages.preview, 1)} s ago`);
  }
  updateTrack(state.track);
}

async function updateTrack(summary) {
  if (track.fetching) return;
  if (summary.generation !== track.generation) {
    track.generation = summary.generation;
    track.points = [];
  }
  if (summary.size <= track.points.length) {
    drawTrack();
    return;
  }
  track.fetching = true;
  try {
    const reply = await fetch(`/api/track?from=${track.points.length}`);
    const part = await reply.json();
    if (part.generation === track.generation && part.from === track.points.length) track.points.push(...part.points);
  } catch (error) {
    // The stream's own error handler reports a lost server; the next state retries.
  } finally {
    track.fetching = false;
  }
  drawTrack();
}

function drawTrack() {
  const canvas = $("track");
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  const points = track.points;
  document.body.dataset.trackDrawn = points.length;
  setText("track-count", `${points.length} poses`);
  if (points.length === 0) return;
  let minX = Infinity, maxX = -Infinity, minZ = Infinity, maxZ = -Infinity;
  for (const [x, z] of points) {
    minX = Math.min(minX, x); maxX = Math.max(maxX, x);
    minZ = Math.min(minZ, z); maxZ = Math.max(maxZ, z);
  }
  const margin = 24;
  const span = Math.max(maxX - minX, maxZ - minZ, 1e-6);
  const scale = Math.min(canvas.width - 2 * margin, canvas.height - 2 * margin) / span;
  const cx = (minX + maxX) / 2, cz = (minZ + maxZ) / 2;
  // Seen from above: x to the right, the first camera's forward (z) up the screen.
  const at = ([x, z]) => [canvas.width / 2 + (x - cx) * scale, canvas.height / 2 - (z - cz) * scale];
  drawScaleBar(g, canvas, scale);
  g.strokeStyle = "#4fc3f7";
  g.lineWidth = 2;
  g.beginPath();
  points.forEach((p, i) => { const [u, v] = at(p); if (i === 0) g.moveTo(u, v); else g.lineTo(u, v); });
  g.stroke();
  const [su, sv] = at(points[0]);
  g.fillStyle = "#4caf50";
  g.fillRect(su - 5, sv - 5, 10, 10);
  g.strokeStyle = "#f44336";
  for (const r of latest ? latest.track.resets : []) {
    const [u, v] = at(r);
    g.beginPath(); g.moveTo(u - 5, v - 5); g.lineTo(u + 5, v + 5); g.moveTo(u + 5, v - 5); g.lineTo(u - 5, v + 5);
    g.stroke();
  }
  const [cu, cv] = at(points[points.length - 1]);
  g.fillStyle = "#ff9800";
  g.beginPath(); g.moveTo(cu, cv - 8); g.lineTo(cu - 6, cv + 5); g.lineTo(cu + 6, cv + 5); g.closePath(); g.fill();
}

function drawScaleBar(g, canvas, pixelsPerUnit) {
  const metric = latest && latest.status && latest.status.scale_is_metric;
  let length = Math.pow(10, Math.floor(Math.log10(100 / pixelsPerUnit)));
  if (length * pixelsPerUnit < 50) length *= 5;
  const pixels = length * pixelsPerUnit;
  g.strokeStyle = "#97a1ab";
  g.fillStyle = "#97a1ab";
  g.lineWidth = 1;
  g.beginPath(); g.moveTo(10, canvas.height - 10); g.lineTo(10 + pixels, canvas.height - 10); g.stroke();
  g.font = "12px sans-serif";
  g.fillText(`${length} ${metric ? "m" : "units"}`, 10, canvas.height - 16);
}

function plot(id, label, series) {
  const canvas = $(id);
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  g.font = "12px sans-serif";
  g.fillStyle = "#97a1ab";
  g.fillText(label, 6, 14);
  if (history.length < 2) return;
  const t0 = history[0].t, t1 = history[history.length - 1].t;
  let max = 1;
  for (const s of series) for (const h of history) max = Math.max(max, s.value(h));
  g.fillText(fixed(max, 0), canvas.width - 40, 14);
  series.forEach((s, k) => {
    g.strokeStyle = s.colour;
    g.fillStyle = s.colour;
    g.fillText(s.name, 6 + 110 * k, canvas.height - 4);
    g.beginPath();
    history.forEach((h, i) => {
      const u = 4 + (canvas.width - 8) * (t1 > t0 ? (h.t - t0) / (t1 - t0) : 1);
      const v = canvas.height - 18 - (canvas.height - 38) * (s.value(h) / max);
      if (i === 0) g.moveTo(u, v); else g.lineTo(u, v);
    });
    g.stroke();
  });
}

function drawPlots() {
  const minutes = history.length > 1 ? fixed((history[history.length - 1].t - history[0].t) / 60, 1) : "0";
  plot("plot-inliers", `inliers (last ${minutes} min)`, [{ name: "inliers", colour: "#00dc00", value: (h) => h.inliers }]);
  plot("plot-latency", "latency and time per frame [ms]", [
    { name: "latency mean", colour: "#4fc3f7", value: (h) => h.latency_mean_ms },
    { name: "latency max", colour: "#ff9800", value: (h) => h.latency_max_ms },
    { name: "ms per frame", colour: "#ce93d8", value: (h) => h.total_ms }]);
  const step = (key) => (h) => h[key];
  plot("plot-drops", "dropped frames and overruns per status period", [
    { name: "dropped", colour: "#f44336", value: step("dropped_step") },
    { name: "overruns", colour: "#ffeb3b", value: step("overruns_step") }]);
}

async function refreshHistory() {
  try {
    const reply = await fetch("/api/history");
    const entries = await reply.json();
    entries.forEach((h, i) => {
      const before = i > 0 ? entries[i - 1] : h;
      h.dropped_step = Math.max(0, h.dropped - before.dropped);
      h.overruns_step = Math.max(0, h.overruns - before.overruns);
    });
    history = entries;
    drawPlots();
  } catch (error) {
    // Shown by the stream's state; tried again on the next round.
  }
}

$("preview").addEventListener("load", () => {
  previewsLoaded += 1;
  document.body.dataset.previewsLoaded = previewsLoaded;
});

function connect() {
  const events = new EventSource("/api/events");
  events.addEventListener("state", (event) => {
    setText("connection", "live");
    showState(JSON.parse(event.data));
  });
  events.onerror = () => {
    // EventSource reconnects by itself; until it does, what is shown is marked as old.
    setText("connection", "dashboard server unreachable: retrying…");
    document.body.dataset.stale = "yes";
  };
}

document.body.dataset.poses = 0;
document.body.dataset.previewsLoaded = 0;
document.body.dataset.trackDrawn = 0;
connect();
refreshHistory();
setInterval(refreshHistory, 5000);
