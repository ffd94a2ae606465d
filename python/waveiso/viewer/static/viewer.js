// The waveiso viewer page: builds its controls from /api/config, turns mouse input into camera
// requests on the websocket /api/ws, and draws the JPEG frames the server renders.
//
// Requests: at most one per animation frame. While the user drags (orbit, pan, a slider) or
// turns the wheel, requests are previews (the server renders them smaller); releasing sends one
// full-resolution request. The server renders only the newest waiting request, so the page never
// waits for stale positions. window.waveisoViewer exposes counters and the last frame's header,
// for tests and for a look from the browser's console.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  const canvas = $("frame");
  const context = canvas.getContext("2d");
  const hook = (window.waveisoViewer = { ready: false, frames: 0, fullFrames: 0, previewFrames: 0, last: null,
                                         errors: [], screenshots: 0, state: null });

  // ---- small vector helpers (3-vectors as arrays) -----------------------------------------------
  const add = (a, b) => a.map((v, i) => v + b[i]);
  const sub = (a, b) => a.map((v, i) => v - b[i]);
  const scale = (a, s) => a.map((v) => v * s);
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.sqrt(dot(a, a));
  const unit = (a) => scale(a, 1 / norm(a));
  const clamp = (x, lo, hi) => Math.min(hi, Math.max(lo, x));

  const MAX_ELEVATION = (89 * Math.PI) / 180; // keeps up from being parallel to the view direction
  const ORBIT_PER_PIXEL = 0.008; // radians
  const ZOOM_PER_WHEEL_UNIT = 0.0015;
  const SETTLE_MS = 250; // after the last wheel turn or key press, the full frame
  const KEY_ORBIT = (5 * Math.PI) / 180;
  const KEY_ZOOM = 1.1;

  const state = {
    config: null, ws: null, seq: 0, shownSeq: -1, want: null, flushQueued: false,
    iso: 0, params: {}, orbit: null, initialOrbit: null, width: 1, height: 1, frameTimes: [],
  };
  hook.state = state;

  // ---- camera: an orbit about the target, around the initial camera's up ------------------------
  function orbitFrom(camera) {
    const up = unit(camera.up);
    const offset = sub(camera.eye, camera.target);
    const distance = norm(offset);
    const along = dot(offset, up);
    let radial = sub(offset, scale(up, along));
    if (norm(radial) < 1e-9 * distance) radial = Math.abs(up[0]) < 0.9 ? cross(up, [1, 0, 0]) : cross(up, [0, 1, 0]);
    const e1 = unit(radial);
    return { up, e1, e2: cross(up, e1), target: camera.target.slice(), distance, azimuth: 0,
             elevation: Math.asin(clamp(along / distance, -1, 1)), fov_y: camera.fov_y };
  }

  function eyeOf(o) {
    const c = Math.cos(o.elevation);
    const direction = add(add(scale(o.e1, c * Math.cos(o.azimuth)), scale(o.e2, c * Math.sin(o.azimuth))),
                          scale(o.up, Math.sin(o.elevation)));
    return add(o.target, scale(direction, o.distance));
  }

  function pan(o, dx, dy) {
    const forward = unit(sub(o.target, eyeOf(o)));
    const right = unit(cross(forward, o.up));
    const upScreen = cross(right, forward);
    const worldPerPixel = (2 * o.distance * Math.tan((o.fov_y * Math.PI) / 360)) / canvas.clientHeight;
    o.target = add(o.target, scale(add(scale(right, -dx), scale(upScreen, dy)), worldPerPixel));
  }

  // ---- requests ---------------------------------------------------------------------------------
  function currentRequest(preview) {
    const o = state.orbit;
    return { seq: state.seq, preview, width: state.width, height: state.height, iso: state.iso,
             camera: { eye: eyeOf(o), target: o.target, up: o.up, fov_y: o.fov_y }, params: { ...state.params } };
  }

  // full: the final frame of an interaction; otherwise a preview (a pending full request stays full).
  function schedule(full) {
    state.want = full || state.want === "full" ? "full" : "preview";
    if (!state.flushQueued) {
      state.flushQueued = true;
      requestAnimationFrame(flush);
    }
  }

  function flush() {
    state.flushQueued = false;
    if (!state.want || !state.ws || state.ws.readyState !== WebSocket.OPEN) return;
    state.seq += 1;
    state.ws.send(JSON.stringify(currentRequest(state.want === "preview")));
    state.want = null;
  }

  // ---- frames -----------------------------------------------------------------------------------
  async function onFrame(buffer) {
    const length = new DataView(buffer).getUint32(0);
    const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, length)));
    if (header.seq < state.shownSeq) return;
    const bitmap = await createImageBitmap(new Blob([new Uint8Array(buffer, 4 + length)], { type: "image/jpeg" }));
    if (header.seq < state.shownSeq) { bitmap.close(); return; } // a newer frame was drawn meanwhile
    state.shownSeq = header.seq;
    context.imageSmoothingEnabled = true;
    context.drawImage(bitmap, 0, 0, canvas.width, canvas.height);
    bitmap.close();
    state.frameTimes.push(performance.now());
    hook.frames += 1;
    if (header.preview) hook.previewFrames += 1;
    else hook.fullFrames += 1;
    hook.last = header;
    showStats(header);
    if (header.warnings && header.warnings.length) setStatus(header.warnings.join("\n"), "warning");
    else if (!header.preview) setStatus("", "");
  }

  function connect() {
    const ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/api/ws`);
    ws.binaryType = "arraybuffer";
    ws.onopen = () => { setStatus("", ""); schedule(true); };
    ws.onmessage = (event) => {
      if (typeof event.data !== "string") { onFrame(event.data); return; }
      const message = JSON.parse(event.data);
      if (message.type === "error") { hook.errors.push(message.message); setStatus(message.message, "error"); }
    };
    ws.onclose = () => {
      if (state.ws === ws) state.ws = null;
      setStatus("disconnected from the waveiso server; retrying…", "error");
      setTimeout(connect, 1000);
    };
    state.ws = ws;
  }

  // ---- readouts ---------------------------------------------------------------------------------
  function setStatus(text, kind) {
    const status = $("status");
    status.textContent = text;
    status.className = kind;
  }

  const FIRST = ["render_ms", "encode_ms", "dropped", "size", "hits", "rays", "mrays_per_s", "degree", "method",
                 "rootfinder", "composition", "backend", "threads", "octree_build_ms", "octree_built"];

  function format(key, value) {
    if (typeof value === "number" && !Number.isInteger(value)) return key.endsWith("_ms") ? value.toFixed(1) : value.toPrecision(4);
    if (typeof value === "number" && key.endsWith("_bytes")) return `${(value / 1048576).toFixed(1)} MiB`;
    return String(value);
  }

  // Frames drawn in the last second, and the last frame's render time; updated twice a second.
  function showRate() {
    const now = performance.now();
    while (state.frameTimes.length && now - state.frameTimes[0] > 1000) state.frameTimes.shift();
    const last = hook.last ? ` · ${hook.last.stats.render_ms.toFixed(1)} ms` : "";
    $("fps").textContent = `${state.frameTimes.length} fps${last}`;
  }

  function showStats(header) {
    showRate();
    // Every scalar the renderer reports is shown, the usual ones first: new figures appear by themselves.
    const values = { ...header.stats, encode_ms: header.encode_ms, dropped: header.dropped,
                     size: `${header.width}×${header.height}${header.preview ? " (preview)" : ""}` };
    delete values.width; delete values.height;
    const keys = [...FIRST.filter((k) => k in values), ...Object.keys(values).filter((k) => !FIRST.includes(k)).sort()];
    const rows = keys.filter((k) => values[k] !== null && typeof values[k] !== "object")
      .map((k) => `<tr><td>${k}</td><td>${format(k, values[k])}</td></tr>`);
    $("stats").innerHTML = rows.join("");
  }

  // ---- controls, built from the configuration ---------------------------------------------------
  function applies(control) {
    if (!control.when) return true;
    return Object.entries(control.when).every(([name, values]) => values.includes(state.params[name]));
  }

  // An optional control (the LOD slider) is off while its value is null: its check box stays
  // usable, its slider does not.
  function updateEnabled() {
    for (const control of state.config.controls) {
      const on = applies(control);
      if (control.optional) $(`control-${control.name}-on`).disabled = !on;
      $(`control-${control.name}`).disabled = !on || state.params[control.name] === null;
    }
  }

  function buildControl(control) {
    const label = document.createElement("label");
    label.textContent = control.label;
    label.htmlFor = `control-${control.name}`;
    state.params[control.name] = control.value;
    if (control.kind === "select") {
      const select = document.createElement("select");
      select.id = label.htmlFor;
      control.options.forEach((option, k) => select.add(new Option(option.label, String(k))));
      select.value = String(control.options.findIndex((o) => o.value === control.value));
      select.addEventListener("change", () => {
        state.params[control.name] = control.options[Number(select.value)].value;
        updateEnabled();
        schedule(true);
      });
      $("controls").append(label, select);
      return;
    }
    const slider = document.createElement("input");
    Object.assign(slider, { id: label.htmlFor, type: "range", min: control.min, max: control.max, step: control.step,
                            value: control.value === null ? control.start : control.value });
    const readout = document.createElement("output");
    readout.textContent = control.value === null ? "off" : control.value;
    const set = (full) => {
      state.params[control.name] = Number(slider.value);
      readout.textContent = slider.value;
      schedule(full);
    };
    slider.addEventListener("input", () => set(false));
    slider.addEventListener("change", () => set(true));
    const row = document.createElement("div");
    row.className = "row";
    if (control.optional) {
      const toggle = document.createElement("input");
      Object.assign(toggle, { id: `${label.htmlFor}-on`, type: "checkbox", checked: control.value !== null,
                              title: `${control.label}: on or off` });
      toggle.setAttribute("aria-label", `${control.label} on`);
      toggle.addEventListener("change", () => {
        if (toggle.checked) set(true);
        else { state.params[control.name] = null; readout.textContent = "off"; schedule(true); }
        updateEnabled();
      });
      row.append(toggle);
    }
    row.append(slider, readout);
    $("controls").append(label, row);
  }

  function setIso(value, full) {
    const [lo, hi] = state.config.volume.value_range;
    state.iso = clamp(value, lo, hi);
    $("iso").value = state.iso;
    $("iso-number").value = Number(state.iso.toPrecision(6));
    schedule(full);
  }

  function buildIso(config) {
    const [lo, hi] = config.volume.value_range;
    const slider = $("iso");
    const number = $("iso-number");
    const step = hi > lo ? (hi - lo) / 1000 : 1;
    Object.assign(slider, { min: lo, max: hi, step });
    Object.assign(number, { min: lo, max: hi, step: "any" });
    slider.addEventListener("input", () => setIso(Number(slider.value), false));
    slider.addEventListener("change", () => setIso(Number(slider.value), true));
    number.addEventListener("change", () => { if (Number.isFinite(Number(number.value))) setIso(Number(number.value), true); });
    for (const value of config.isovalues) {
      const button = document.createElement("button");
      button.type = "button";
      button.textContent = Number(value.toPrecision(4));
      button.title = "suggested isovalue (Otsu threshold, as waveiso info)";
      button.addEventListener("click", () => setIso(value, true));
      $("isovalues").append(button);
    }
    setIso(config.iso, true);
  }

  // ---- mouse ------------------------------------------------------------------------------------
  function bindMouse() {
    let drag = null;
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    canvas.addEventListener("pointerdown", (e) => {
      drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
      canvas.setPointerCapture(e.pointerId);
      canvas.classList.add("dragging");
    });
    canvas.addEventListener("pointermove", (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x;
      const dy = e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      const o = state.orbit;
      if (drag.pan) pan(o, dx, dy);
      else {
        o.azimuth -= dx * ORBIT_PER_PIXEL;
        o.elevation = clamp(o.elevation + dy * ORBIT_PER_PIXEL, -MAX_ELEVATION, MAX_ELEVATION);
      }
      schedule(false);
    });
    const release = (e) => {
      if (!drag) return;
      drag = null;
      canvas.releasePointerCapture(e.pointerId);
      canvas.classList.remove("dragging");
      schedule(true);
    };
    canvas.addEventListener("pointerup", release);
    canvas.addEventListener("pointercancel", release);
    let settle = null;
    const previewThenSettle = () => {
      schedule(false);
      clearTimeout(settle);
      settle = setTimeout(() => schedule(true), SETTLE_MS);
    };
    const zoom = (factor) => {
      const d0 = state.initialOrbit.distance;
      state.orbit.distance = clamp(state.orbit.distance * factor, d0 * 1e-3, d0 * 1e3);
    };
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      zoom(Math.exp(e.deltaY * ZOOM_PER_WHEEL_UNIT));
      previewThenSettle();
    }, { passive: false });
    canvas.addEventListener("dblclick", resetView);
    // Keyboard, on the focused image: arrows orbit (as dragging that way), + and - zoom, 0 resets.
    canvas.addEventListener("keydown", (e) => {
      const o = state.orbit;
      const moves = {
        ArrowLeft: () => { o.azimuth += KEY_ORBIT; },
        ArrowRight: () => { o.azimuth -= KEY_ORBIT; },
        ArrowUp: () => { o.elevation = clamp(o.elevation - KEY_ORBIT, -MAX_ELEVATION, MAX_ELEVATION); },
        ArrowDown: () => { o.elevation = clamp(o.elevation + KEY_ORBIT, -MAX_ELEVATION, MAX_ELEVATION); },
        "+": () => zoom(1 / KEY_ZOOM), "=": () => zoom(1 / KEY_ZOOM), "-": () => zoom(KEY_ZOOM),
      };
      if (e.key === "0") { resetView(); return; }
      if (!moves[e.key]) return;
      e.preventDefault();
      moves[e.key]();
      previewThenSettle();
    });
  }

  function resetView() {
    state.orbit = structuredClone(state.initialOrbit);
    schedule(true);
  }

  function resize() {
    const dpr = window.devicePixelRatio || 1;
    const max = state.config.max_side;
    state.width = clamp(Math.round(canvas.clientWidth * dpr), 1, max);
    state.height = clamp(Math.round(canvas.clientHeight * dpr), 1, max);
    if (canvas.width !== state.width || canvas.height !== state.height) {
      canvas.width = state.width;
      canvas.height = state.height;
      state.shownSeq = -1; // the resized canvas is blank: draw whatever comes next
      schedule(true);
    }
  }

  // ---- screenshot -------------------------------------------------------------------------------
  async function screenshot() {
    const response = await fetch("/api/screenshot", {
      method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(currentRequest(false)) });
    if (!response.ok) {
      const message = (await response.json().catch(() => ({ message: response.statusText }))).message;
      setStatus(`screenshot: ${message}`, "error");
      return;
    }
    const disposition = response.headers.get("Content-Disposition") || "";
    const match = /filename="([^"]+)"/.exec(disposition);
    const link = document.createElement("a");
    link.href = URL.createObjectURL(await response.blob());
    link.download = match ? match[1] : "waveiso.png";
    document.body.append(link);
    link.click();
    link.remove();
    setTimeout(() => URL.revokeObjectURL(link.href), 60000);
    hook.screenshots += 1;
  }

  // ---- start ------------------------------------------------------------------------------------
  async function start() {
    const config = await (await fetch("/api/config")).json();
    state.config = config;
    document.title = `waveiso · ${config.name}`;
    $("name").textContent = config.name;
    const v = config.volume;
    $("volume").textContent = `${v.dims.join("×")} ${v.dtype}, spacing ${v.spacing.map((s) => Number(s.toPrecision(4))).join(" ")}, ` +
      `values ${v.value_range.map((x) => Number(x.toPrecision(6))).join(" … ")}`;
    state.initialOrbit = orbitFrom(config.camera);
    state.orbit = structuredClone(state.initialOrbit);
    config.controls.forEach(buildControl);
    updateEnabled();
    buildIso(config);
    bindMouse();
    $("reset").addEventListener("click", resetView);
    $("screenshot").addEventListener("click", screenshot);
    new ResizeObserver(resize).observe(canvas);
    resize();
    connect();
    setInterval(showRate, 500);
    hook.ready = true;
  }

  start().catch((e) => setStatus(`could not start: ${e}`, "error"));
})();
