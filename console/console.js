// The rig console: live orbits, spectra, a waterfall, the state, the ground
// truth (/rig/truth: the fault and its lines) and the detector's score from
// the rig's Foxglove endpoint, and its commands
// (speed, dampers, a fault) sent back through it. Everything is decoded from
// the advertised ros2msg schemas (ros2msg.js); plots are plain canvas.
"use strict";

const params = new URLSearchParams(location.search);
const URL_WS = params.get("ws") || "ws://127.0.0.1:8765";
const HISTORY = 8192; // samples kept per channel: the spectra's length (0.32 s at 25.6 kHz)
const ORBIT = 1024; // samples of an orbit
const F_MAX = 600; // Hz shown in the spectra (1x lines and the first fault harmonics at the rig's speeds)
const COLORS = { trace: "#4cc2ff", lp: "#ffb000", hp: "#ff5fd2", fault: "#ff4040", grid: "#26303a", text: "#8a96a3" };
const LOCATIONS = ["inner ring", "outer ring", "roller"];

const rig = {
  state: null,
  truth: null, // the latest RigTruth: the defects and the bearing's lines
  score: null,
  rate: 0,
  names: { displacement: [], acceleration: [] },
  buffers: new Map(), // channel ("displacement/lp_disc_x") -> {data, filled}
  waterfall: [], // rows of dB values, newest first
  pendingDampers: 0, // wall ms until which the switches show the user's choice
};
// What the browser test reads (and a curious user in the devtools).
globalThis.consoleStatus = { blocks: 0, states: 0, truths: 0, frames: 0, orbitPoints: 0, markers: [], sent: [], errors: [] };

const $ = (id) => document.getElementById(id);

function log(text) {
  const el = $("log");
  el.textContent = `${new Date().toLocaleTimeString()} ${text}\n` + el.textContent.slice(0, 2000);
}

const client = new FoxgloveClient(URL_WS, {
  open: () => { $("link").textContent = `connected to ${URL_WS}`; $("link").className = "up"; },
  close: () => { $("link").textContent = `not connected (${URL_WS})`; $("link").className = "down"; },
  serverInfo: (info) => { $("server").textContent = info.name; },
  wants: (topic) => /\/(displacement|acceleration|state|truth|score)$/.test(topic),
  status: (text) => { log(text); consoleStatus.errors.push(text); },
  message: onMessage,
});

function onMessage(topic, msg) {
  const kind = topic.split("/").pop();
  if (kind === "displacement" || kind === "acceleration") onBlock(kind, msg);
  else if (kind === "state") onState(msg);
  else if (kind === "truth") { consoleStatus.truths++; rig.truth = msg; }
  else if (kind === "score") rig.score = msg;
}

function onBlock(kind, b) {
  consoleStatus.blocks++;
  rig.rate = b.sample_rate_hz;
  const n = b.samples_per_channel;
  if (rig.names[kind].join() !== b.channel_names.join()) {
    rig.names[kind] = b.channel_names;
    fillChannelChoices();
  }
  b.channel_names.forEach((name, i) => {
    const key = `${kind}/${name}`;
    let buf = rig.buffers.get(key);
    if (!buf) rig.buffers.set(key, (buf = new Float64Array(HISTORY)));
    buf.copyWithin(0, n);
    buf.set(b.data.subarray(i * n, (i + 1) * n), HISTORY - n);
  });
}

function fillChannelChoices() {
  const fill = (select, kind, preferred) => {
    const keep = select.dataset.chosen ? select.value : "";
    select.innerHTML = "";
    for (const k of ["displacement", "acceleration"]) {
      for (const name of rig.names[k]) select.add(new Option(`${k} ${name}`, `${k}/${name}`));
    }
    const want = keep || `${kind}/${preferred(rig.names[kind])}`;
    if ([...select.options].some((o) => o.value === want)) select.value = want;
  };
  fill($("spectrum-channel"), "displacement", (names) => names.find((n) => n.endsWith("_x")) || names[0]);
  fill($("envelope-channel"), "acceleration", (names) => names[0]);
}

function onState(s) {
  consoleStatus.states++;
  rig.state = s;
  $("sim-time").textContent = s.sim_time_s.toFixed(2);
  $("lp-speed").textContent = s.lp_speed_rad_s.toFixed(1);
  $("hp-speed").textContent = s.hp_speed_rad_s.toFixed(1);
  $("rtf").textContent = s.real_time_factor.toFixed(2);
  showDampers(s);
}

function showDampers(s) {
  const box = $("dampers");
  if (box.dataset.names !== s.support_names.join()) {
    box.dataset.names = s.support_names.join();
    box.innerHTML = "";
    s.support_names.forEach((name, i) => {
      const label = document.createElement("label");
      label.textContent = name;
      const input = document.createElement("input");
      input.type = "checkbox";
      input.id = `damper-${name}`;
      input.dataset.index = i;
      input.addEventListener("change", sendDampers);
      label.append(input);
      box.append(label);
    });
  }
  if (performance.now() < rig.pendingDampers) return;
  box.querySelectorAll("input").forEach((input) => { input.checked = s.sfd_enabled[input.dataset.index]; });
}

function send(suffix, value) {
  const topic = client.topic(suffix);
  try {
    if (!topic) throw new Error(`the rig advertises no ${suffix}`);
    client.publish(topic, value);
    consoleStatus.sent.push(suffix);
    log(`sent ${suffix} ${JSON.stringify(value)}`);
  } catch (e) {
    log(e.message);
    consoleStatus.errors.push(e.message);
  }
}

function sendDampers() {
  rig.pendingDampers = performance.now() + 1500;
  const enabled = [...$("dampers").querySelectorAll("input")].map((i) => i.checked);
  send("sfd_enable", { enabled });
}

for (const id of ["spectrum-channel", "envelope-channel"]) {
  $(id).addEventListener("change", (e) => { e.target.dataset.chosen = "1"; });
}

$("speed-set").addEventListener("click", () => {
  send("speed_command", {
    target_lp_speed_rad_s: Number($("speed-target").value),
    ramp_rate_rad_s2: Number($("speed-ramp").value),
    speed_ratio: 0.0,
  });
});

$("fault-set").addEventListener("click", () => {
  send("defect_command", {
    present: $("fault-present").checked,
    depth_m: Number($("fault-depth").value) * 1e-6,
    length_m: Number($("fault-length").value) * 1e-3,
    initial_angle_rad: 0.0,
    location: Number($("fault-location").value),
  });
});

// ---- drawing

function channel(key, n) {
  const buf = rig.buffers.get(key);
  return buf ? buf.subarray(HISTORY - n) : null;
}

function drawOrbit(id, prefix) {
  const c = $(id), g = c.getContext("2d");
  g.fillStyle = "#0c1014";
  g.fillRect(0, 0, c.width, c.height);
  const x = channel(`displacement/${prefix}_x`, ORBIT), y = channel(`displacement/${prefix}_y`, ORBIT);
  if (!x || !y) return 0;
  const mean = (a) => a.reduce((s, v) => s + v, 0) / a.length;
  const mx = mean(x), my = mean(y);
  let r = 1e-12;
  for (let i = 0; i < x.length; i++) r = Math.max(r, Math.abs(x[i] - mx), Math.abs(y[i] - my));
  const scale = (0.42 * Math.min(c.width, c.height)) / r, cx = c.width / 2, cy = c.height / 2;
  g.strokeStyle = COLORS.grid;
  g.beginPath(); g.moveTo(cx, 0); g.lineTo(cx, c.height); g.moveTo(0, cy); g.lineTo(c.width, cy); g.stroke();
  g.strokeStyle = COLORS.trace;
  g.lineWidth = 1.5;
  g.beginPath();
  for (let i = 0; i < x.length; i++) {
    const px = cx + (x[i] - mx) * scale, py = cy - (y[i] - my) * scale;
    i ? g.lineTo(px, py) : g.moveTo(px, py);
  }
  g.stroke();
  g.fillStyle = COLORS.text;
  g.fillText(`±${(r * 1e6).toFixed(2)} µm`, 6, 14);
  return x.length;
}

/** The first defect of the latest truth, or null (healthy, or no truth yet). */
function firstDefect() {
  return rig.truth && rig.truth.defects.length > 0 ? rig.truth.defects[0] : null;
}

/** The characteristic lines to mark: [frequency, label, color]. */
function lines(envelopeSpectrum) {
  const s = rig.state, defect = firstDefect();
  if (!s) return [];
  const out = [];
  if (!envelopeSpectrum) {
    out.push([s.lp_freq_hz, "LP 1×", COLORS.lp], [s.hp_freq_hz, "HP 1×", COLORS.hp]);
  }
  if (defect && defect.line_hz > 0) {
    const name = LOCATIONS[defect.location] || "defect";
    for (let k = 1; k <= 3; k++) out.push([k * defect.line_hz, `${name} ${k}×`, COLORS.fault]);
  }
  return out.filter(([f]) => f > 0 && f < F_MAX);
}

function spectrumOf(key, useEnvelope) {
  const x = channel(key, HISTORY);
  if (!x || !rig.rate) return null;
  return Signal.amplitudeSpectrum(useEnvelope ? Signal.envelope(x) : x);
}

function drawSpectrum(id, amp, marks) {
  const c = $(id), g = c.getContext("2d");
  g.fillStyle = "#0c1014";
  g.fillRect(0, 0, c.width, c.height);
  if (!amp) return;
  const df = rig.rate / HISTORY, kmax = Math.min(amp.length, Math.floor(F_MAX / df));
  let peak = 1e-30;
  for (let k = 1; k < kmax; k++) peak = Math.max(peak, amp[k]);
  const px = (f) => (f / F_MAX) * c.width;
  const py = (a) => c.height - 16 - ((Math.max(-80, 20 * Math.log10(a / peak + 1e-12)) + 80) / 80) * (c.height - 24);
  g.fillStyle = COLORS.text;
  g.strokeStyle = COLORS.grid;
  for (let f = 0; f <= F_MAX; f += 100) {
    g.beginPath(); g.moveTo(px(f), 0); g.lineTo(px(f), c.height - 14); g.stroke();
    g.fillText(`${f} Hz`, px(f) + 2, c.height - 3);
  }
  g.strokeStyle = COLORS.trace;
  g.lineWidth = 1;
  g.beginPath();
  for (let k = 1; k < kmax; k++) (k > 1 ? g.lineTo : g.moveTo).call(g, px(k * df), py(amp[k]));
  g.stroke();
  // The marks over the trace: a line must stay visible where the spectrum peaks.
  marks.forEach(([f, label, color], i) => {
    g.strokeStyle = color;
    g.setLineDash([4, 3]);
    g.lineWidth = 2;
    g.beginPath(); g.moveTo(px(f), 10); g.lineTo(px(f), c.height - 14); g.stroke();
    g.setLineDash([]);
    g.fillStyle = color;
    g.fillText(label, px(f) + 3, 10 + 12 * (i % 4));
  });
  g.fillStyle = COLORS.text;
  g.fillText(`0 dB = ${peak.toExponential(2)}`, c.width - 110, 12);
}

function drawWaterfall(amp) {
  const c = $("waterfall"), g = c.getContext("2d");
  if (amp && rig.state) {
    const df = rig.rate / HISTORY, bins = Math.floor(F_MAX / df);
    let peak = 1e-30;
    for (let k = 1; k < bins; k++) peak = Math.max(peak, amp[k]);
    const row = new Float32Array(bins);
    for (let k = 0; k < bins; k++) row[k] = Math.max(-60, 20 * Math.log10(amp[k] / peak + 1e-12));
    rig.waterfall.unshift({ row, lp: rig.state.lp_speed_rad_s });
    rig.waterfall.length = Math.min(rig.waterfall.length, 100);
  }
  const left = 70, h = (c.height - 14) / 100;
  g.fillStyle = "#0c1014";
  g.fillRect(0, 0, c.width, c.height);
  const image = g.createImageData(c.width - left, 1);
  rig.waterfall.forEach(({ row, lp }, r) => {
    for (let x = 0; x < image.width; x++) {
      const v = (row[Math.floor((x / image.width) * row.length)] + 60) / 60; // 0..1
      image.data.set([255 * Math.min(1, 2 * v - 0.6), 255 * Math.min(1, 1.6 * v), 120 + 135 * v - 100 * v * v, 255], 4 * x);
    }
    for (let dy = 0; dy < Math.ceil(h); dy++) g.putImageData(image, left, Math.floor(r * h) + dy);
    if (r % 20 === 0) {
      g.fillStyle = COLORS.text;
      g.fillText(`${lp.toFixed(0)} rad/s`, 4, r * h + 10);
    }
  });
  g.fillStyle = COLORS.text;
  for (let f = 0; f <= F_MAX; f += 100) g.fillText(`${f} Hz`, left + (f / F_MAX) * (c.width - left) + 2, c.height - 3);
}

function showTable(id, rows) {
  $(id).innerHTML = rows.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join("");
}

function showState() {
  const s = rig.state, t = rig.truth, defect = firstDefect();
  if (!s) return;
  const fault = defect
    ? `${LOCATIONS[defect.location]}, ${(defect.depth_m * 1e6).toFixed(1)} µm × ${(defect.length_m * 1e3).toFixed(2)} mm`
    : t ? "none" : "-";
  showTable("state", [
    ["LP target", `${s.target_lp_speed_rad_s.toFixed(1)} rad/s`],
    ["LP / HP", `${s.lp_freq_hz.toFixed(2)} / ${s.hp_freq_hz.toFixed(2)} Hz`],
    ["speed ratio", s.speed_ratio.toFixed(3)],
    ["dampers on", s.support_names.filter((_, i) => s.sfd_enabled[i]).join(", ") || "none"],
    ["max eccentricity", s.sfd_max_eccentricity.map((e) => e.toFixed(2)).join(" ")],
    ["fault", fault],
    ["fault line", defect ? `${defect.line_hz.toFixed(2)} Hz` : "-"],
    ["cage", t ? `${t.cage_freq_hz.toFixed(2)} Hz` : "-"],
    ["overruns / refused", `${s.overruns} / ${s.refused_commands}`],
  ]);
  const sc = rig.score;
  if (sc && sc.reports > 0) {
    showTable("score", [
      ["detector", sc.detector || "-"],
      ["reports (faults)", `${sc.reports} (${sc.fault_reports})`],
      ["detected", sc.detected ? `yes, after ${sc.delay_s.toFixed(2)} s` : "no"],
      ["location correct", sc.location_correct ? "yes" : "no"],
      ["false alarm", sc.false_alarm ? "yes" : "no"],
    ]);
  }
}

function frame() {
  consoleStatus.frames++;
  const lp = drawOrbit("orbit-lp", "lp_disc"), hp = drawOrbit("orbit-hp", "hp_disc");
  consoleStatus.orbitPoints = Math.min(lp, hp);
  const spectrum = spectrumOf($("spectrum-channel").value, false);
  const marks = lines(false), envMarks = lines(true);
  drawSpectrum("spectrum", spectrum, marks);
  drawSpectrum("envelope", spectrumOf($("envelope-channel").value, true), envMarks);
  drawWaterfall(spectrum);
  consoleStatus.markers = [...marks, ...envMarks].map(([f, label]) => `${label} ${f.toFixed(1)} Hz`);
  showState();
}
setInterval(frame, 250);
