// The deixis viewer: the user's room and the avatar's room, a timeline, the
// frame's readouts and plots over time. Data comes from a report's inlined
// files, from URLs (?session=&output=&bvh=&user_room=&avatar_room=), from
// dropped or opened files, or from a live WebSocket (?live=ws://...).
import cssText from './style.css';
import { InputError } from './errors.js';
import { csvKind, parseCsv, SESSION_REQUIRED, OUTPUT_REQUIRED } from './csv.js';
import { parseBvh } from './bvh.js';
import { parseRoom } from './room.js';
import { buildDataset, actAt } from './dataset.js';
import { Stage } from './scene3d.js';
import { Plot } from './plots.js';
import { palette, css } from './palette.js';
import { LiveStream } from './live.js';

const style = document.createElement('style');
style.textContent = cssText;
document.head.appendChild(style);

const h = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v; else if (k === 'text') e.textContent = v; else e.setAttribute(k, v);
  }
  e.append(...children);
  return e;
};

// ---- layout ---------------------------------------------------------------
const ui = {};
function buildPage() {
  document.title = 'deixis viewer';
  ui.error = h('div', { id: 'error', role: 'alert', class: 'error', hidden: '' });
  ui.title = h('h1', { id: 'title', text: 'deixis viewer' });
  ui.file = h('input', { type: 'file', id: 'file-input', multiple: '', accept: '.csv,.bvh,.json', 'aria-label': 'Open session, output, BVH or room files' });
  ui.layout = h('select', { id: 'layout', 'aria-label': 'Layout of the two rooms' },
    h('option', { value: 'side', text: 'rooms side by side' }), h('option', { value: 'overlay', text: 'rooms overlaid' }));
  const modeSelect = (id, who) => h('select', { id, 'aria-label': `${who} camera` },
    h('option', { value: 'orbit', text: `${who}: orbit` }), h('option', { value: 'eyes', text: `${who}: own eyes` }));
  ui.userMode = modeSelect('user-camera', 'user');
  ui.avatarMode = modeSelect('avatar-camera', 'avatar');
  ui.effectors = h('input', { type: 'checkbox', id: 'show-effectors', checked: '' });
  ui.help = h('button', { id: 'help-button', type: 'button', 'aria-expanded': 'false', text: 'Keys (?)' });
  const header = h('header', {}, ui.title,
    h('label', { class: 'file-label' }, 'Open files ', ui.file), ui.layout, ui.userMode, ui.avatarMode,
    h('label', {}, ui.effectors, ' network effectors'), ui.help);
  ui.helpPanel = h('div', { id: 'help', class: 'help', hidden: '' });
  ui.helpPanel.innerHTML = `<table>
    <tr><th>Space</th><td>play / pause</td></tr>
    <tr><th>&larr; &rarr;</th><td>one frame back / forward (Shift: one second)</td></tr>
    <tr><th>Home End</th><td>first / last frame</td></tr>
    <tr><th>[ ]</th><td>slower / faster</td></tr>
    <tr><th>C, Shift+C</th><td>next / previous completion state</td></tr>
    <tr><th>O</th><td>rooms side by side / overlaid</td></tr>
    <tr><th>U, A</th><td>user's / avatar's camera: orbit or from the head</td></tr>
    <tr><th>?</th><td>this help</td></tr></table>`;
  ui.stage = h('div', { id: 'stage', class: 'stage' });
  ui.legend = h('div', { class: 'legend', 'aria-label': 'Legend' });
  for (const [name, c, shape] of [['head', palette.head, '●'], ['wrist', palette.wrist, '■'], ['fingertip', palette.fingertip, '•'],
    ['target', palette.target, '◆'], ['eye-fingertip ray', palette.ray, '—'], ['avatar skeleton', palette.skeleton, '●—'], ['room object', palette.object, '▢']]) {
    ui.legend.append(h('span', {}, h('b', { style: `color:${css(c)}`, text: shape }), ` ${name}`));
  }
  ui.legend.append(h('span', { class: 'legend-timeline' }, 'timeline: ', h('b', { style: `color:${css(palette.head)};opacity:.5`, text: '▬' }), ' pointing ',
    h('b', { style: `color:${css(palette.target)};opacity:.6`, text: '▬' }), ' touching ', h('b', { text: '▲' }), ' completion state ', h('b', { text: '|' }), ' gaze, begin, end'));
  ui.play = h('button', { id: 'play', type: 'button', 'aria-label': 'Play', text: '▶ play' });
  ui.speed = h('select', { id: 'speed', 'aria-label': 'Playback speed' },
    ...[0.25, 0.5, 1, 2, 4].map((s) => h('option', { value: String(s), text: `${s}x` })));
  ui.speed.value = '1';
  ui.slider = h('input', { id: 'scrub', type: 'range', min: '0', max: '0', step: '1', value: '0', 'aria-label': 'Frame' });
  ui.marks = h('canvas', { id: 'marks', class: 'marks', 'aria-hidden': 'true' });
  ui.clock = h('span', { id: 'clock', class: 'clock', 'aria-live': 'off' });
  const timeline = h('div', { class: 'timeline' }, ui.play, ui.speed, h('div', { class: 'scrub' }, ui.slider, ui.marks), ui.clock);
  const row = (label, id) => h('tr', {}, h('th', { text: label }), h('td', { id, 'data-value': '' }));
  ui.readouts = h('table', { id: 'readouts', class: 'readouts' },
    h('tr', {}, h('th', { colspan: '2', text: 'This frame' })),
    row('frame', 'ro-frame'), row('time', 'ro-time'), row('action', 'ro-action'), row('state', 'ro-state'),
    h('tr', {}, h('th', { colspan: '2', text: "Avatar (its root frame)" })),
    row('horizontal ray error HE', 'ro-avatar-he'), row('vertical ray error VE', 'ro-avatar-ve'), row('fingertip to target', 'ro-avatar-pe'),
    h('tr', {}, h('th', { colspan: '2', text: "User (their root frame)" })),
    row('horizontal ray error HE', 'ro-user-he'), row('vertical ray error VE', 'ro-user-ve'), row('fingertip to target', 'ro-user-pe'));
  ui.plots = h('div', { class: 'plots' });
  ui.drop = h('div', { id: 'drop', class: 'drop', hidden: '' }, 'Drop session, output, BVH or room files');
  ui.empty = h('div', { id: 'empty', class: 'empty' },
    'Open or drop a session CSV, a deixis retarget output CSV, a BVH and room descriptions; or give them as URLs: ?session=…&output=…&bvh=…&user_room=…&avatar_room=…; or a live stream: ?live=ws://…');
  document.body.append(header, ui.error, ui.helpPanel,
    h('main', {}, h('div', { class: 'left' }, ui.stage, ui.legend, timeline, ui.plots), h('aside', {}, ui.readouts)), ui.drop, ui.empty);
}

// ---- state ----------------------------------------------------------------
let stage, plots = [], data = null, frame = 0;
const loaded = { session: null, output: null, bvh: null, userRoom: null, avatarRoom: null, names: {}, avatarYawDeg: undefined, userYawDeg: undefined };
const play = { on: false, speed: 1, t0: 0, f0: 0 };
let errors = [];
// The 3D view's resolution while playing (device pixels; full resolution when paused).
let PLAYBACK_PIXELS = 200000;

function showErrors(list) {
  errors = list;
  ui.error.hidden = list.length === 0;
  ui.error.replaceChildren(...list.map((e) => h('div', { text: e })));
}

/// Parses one file by its content; returns [slot, value] or throws InputError.
function parseFile(name, text) {
  const head = text.slice(0, 200).trimStart();
  if (head.startsWith('HIERARCHY')) return ['bvh', parseBvh(text, name)];
  if (head.startsWith('{')) return [/user/i.test(name) ? 'userRoom' : 'avatarRoom', parseRoom(text, name)];
  const kind = csvKind(text);
  if (kind === 'session') return ['session', parseCsv(text, name, SESSION_REQUIRED)];
  if (kind === 'output') return ['output', parseCsv(text, name, OUTPUT_REQUIRED)];
  throw new InputError(name, 'line 1', 'neither a session CSV (user_target_x), an output CSV (ik_tip_px), a BVH (HIERARCHY) nor a room (JSON)');
}

/// Loads named texts [{name, text, slot?}]; a file that fails is reported and
/// what was loaded before stays.
function loadTexts(files) {
  const problems = [];
  const next = { ...loaded, names: { ...loaded.names } };
  for (const f of files) {
    try {
      if (typeof f.text !== 'string') throw new InputError(f.name, '', f.error || 'could not be read');
      const [slot, value] = parseFile(f.name, f.text);
      const s = f.slot || slot;
      next[s] = value;
      next.names[s] = f.name;
    } catch (e) {
      problems.push(e instanceof InputError ? e.message : `${f.name}: ${e.message}`);
    }
  }
  performance.mark('deixis-parsed');
  let d = null;
  if (next.session || next.output) {
    try { d = buildDataset(next); } catch (e) {
      problems.push(e.message);
      // Keep what fits: the CSVs alone when the BVH is the odd one out.
      try { next.bvh = null; d = buildDataset(next); } catch (e2) { d = null; }
    }
  }
  performance.mark('deixis-analysed');
  if (d) { Object.assign(loaded, next); setData(d); }
  performance.mark('deixis-plotted');
  showErrors(problems);
}

function labelStage() {
  const v = stage.views;
  const mode = (k) => (v[k].mode === 'eyes' ? 'from the head' : 'orbit: drag to turn, wheel to zoom');
  v.user.label.textContent = `user's room (${mode('user')})`;
  v.avatar.label.textContent = stage.layout === 'overlay' ? `both rooms overlaid on the avatar's root frame, the user's target outlined (${mode('avatar')})` : `avatar's room (${mode('avatar')})`;
}

function setData(d, keepView = false) {
  keepView = keepView && !!data;
  data = d;
  labelStage();
  ui.empty.hidden = true;
  const names = [d.names.session, d.names.output, d.names.bvh].filter(Boolean).join(', ');
  ui.title.textContent = loaded.title || `deixis viewer: ${names}`;
  ui.slider.max = String(d.rows - 1);
  const rooms = stage.rooms;
  if (d.parents) rooms.avatar.setSkeleton(d.parents); else rooms.avatar.setSkeleton([]);
  rooms.user.setFloor(d.userFloorY ?? 0);
  rooms.avatar.setFloor(d.avatarFloorY ?? 0);
  rooms.user.setObjects(d.userRoom ? d.userRoom.objects : []);
  rooms.avatar.setObjects(d.avatarRoom ? d.avatarRoom.objects : []);
  rooms.user.scene.visible = !!d.session;
  // Orbit cameras: behind the person's right shoulder, looking where they face.
  const place = (k, head, yawDeg) => {
    const a = (yawDeg * Math.PI) / 180, fx = Math.sin(a), fz = Math.cos(a), rx = Math.cos(a), rz = -Math.sin(a);
    stage.setOrbit(k, [head[0] - 2.6 * fx + 1.4 * rx, head[1] + 0.7, head[2] - 2.6 * fz + 1.4 * rz],
      [head[0] + 0.8 * fx, head[1] - 0.5, head[2] + 0.8 * fz], 55);
  };
  if (keepView) { /* a live stream grows: the cameras stay where the viewer put them */ }
  else if (d.session) place('user', d.userRootOrigin, d.userYawDeg);
  if (keepView) { /* likewise */ } else if (d.output) { const c = d.output.columns; place('avatar', [c.head_px[0], c.head_py[0], c.head_pz[0]], d.avatarYawDeg); }
  else if (d.session) place('avatar', [0, d.userRootOrigin[1], 0], d.avatarYawDeg);
  if (d.session) {
    // Overlaid: the user's root (their first head position, or their room's placement) onto the avatar's.
    const ar = d.avatarRoom ? d.avatarRoom.placement.position : d.output ? [d.output.columns.head_px[0], d.output.columns.head_py[0], d.output.columns.head_pz[0]] : [0, 0, 0];
    const ur = d.userRoom ? d.userRoom.placement.position : d.userRootOrigin;
    stage.setOverlayAlignment(ur, d.userYawDeg, ar, d.avatarYawDeg);
  }
  const cs = d.completionFrames;
  plots[0].setData(d.avatar ? d.avatar.he : null, d.time, cs);
  plots[1].setData(d.avatar ? d.avatar.ve : null, d.time, cs);
  plots[2].setData(d.avatar ? d.avatar.pe : null, d.time, cs);
  drawMarks();
  if (!keepView) pause();
  setFrame(Math.min(frame, d.rows - 1), true);
}

// The timeline strip: acts as bands (pointing: hatched blue, touching: solid orange) and the states as ticks.
function drawMarks() {
  const c = ui.marks, r = c.getBoundingClientRect();
  c.width = Math.max(1, Math.floor(r.width)); c.height = 14;
  const g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  if (!data) return;
  const x = (i) => (i / Math.max(1, data.rows - 1)) * (c.width - 1);
  for (const a of data.acts) {
    g.fillStyle = a.action === 'touching' ? css(palette.target) : css(palette.head);
    g.globalAlpha = 0.35;
    g.fillRect(x(a.start), 0, Math.max(1, x(a.end - 1) - x(a.start)), 6);
    g.globalAlpha = 1;
    g.fillStyle = '#000';
    for (const [f, hgt] of [[a.gaze, 3], [a.begin, 3], [a.endState, 3]]) if (f >= 0) g.fillRect(x(f), 6, 1, hgt + 2);
    if (a.cs >= 0) { g.beginPath(); g.moveTo(x(a.cs), 6); g.lineTo(x(a.cs) - 4, 14); g.lineTo(x(a.cs) + 4, 14); g.fill(); }
  }
}

// Two decimals, and no '-0.00'; a frame without a target has no error to show.
const fixed2 = (v) => { const s = v.toFixed(2); return s === '-0.00' ? '0.00' : s; };
const fmt = {
  deg: (v) => (Number.isFinite(v) ? `${fixed2(v)}°` : 'no target'),
  cm: (m) => (Number.isFinite(m) ? `${fixed2(m * 100)} cm` : 'no target'),
};
function setReadout(id, value, text) {
  const e = document.getElementById(id);
  e.textContent = text;
  e.dataset.value = value === null ? '' : String(value);
}

const scratch = { head: { p: [0, 0, 0], q: [0, 0, 0, 1] }, hand: { p: [0, 0, 0], q: [0, 0, 0, 1] }, tip: [0, 0, 0], target: [0, 0, 0] };
function fillPerson(c, i, targetPrefix) {
  const s = scratch;
  s.head.p[0] = c.head_px[i]; s.head.p[1] = c.head_py[i]; s.head.p[2] = c.head_pz[i];
  s.head.q[0] = c.head_qx[i]; s.head.q[1] = c.head_qy[i]; s.head.q[2] = c.head_qz[i]; s.head.q[3] = c.head_qw[i];
  s.hand.p[0] = c.hand_px[i]; s.hand.p[1] = c.hand_py[i]; s.hand.p[2] = c.hand_pz[i];
  s.hand.q[0] = c.hand_qx[i]; s.hand.q[1] = c.hand_qy[i]; s.hand.q[2] = c.hand_qz[i]; s.hand.q[3] = c.hand_qw[i];
  s.tip[0] = c.tip_px[i]; s.tip[1] = c.tip_py[i]; s.tip[2] = c.tip_pz[i];
  return s;
}

/// Shows frame i: scene, readouts, plots' cursors, timeline.
function setFrame(i, force = false) {
  if (!data) return;
  i = Math.max(0, Math.min(data.rows - 1, Math.round(i)));
  if (i === frame && !force) return;
  frame = i;
  const d = data, rooms = stage.rooms;
  const sc = d.session && d.session.columns;
  if (sc) {
    const s = fillPerson(sc, i);
    s.target[0] = sc.user_target_x[i]; s.target[1] = sc.user_target_y[i]; s.target[2] = sc.user_target_z[i];
    rooms.user.setPerson(s.head, s.hand, s.tip, s.target);
    stage.followHead('user', s.head.p, s.head.q);
  }
  if (d.output) {
    const s = fillPerson(d.output.columns, i);
    let target = null;
    if (sc) { s.target[0] = sc.avatar_target_x[i]; s.target[1] = sc.avatar_target_y[i]; s.target[2] = sc.avatar_target_z[i]; target = s.target; }
    rooms.avatar.setPerson(s.head, s.hand, s.tip, target);
    stage.followHead('avatar', s.head.p, s.head.q);
  } else {
    rooms.avatar.setTargetOnly(sc ? [sc.avatar_target_x[i], sc.avatar_target_y[i], sc.avatar_target_z[i]] : null);
  }
  rooms.avatar.markers.visible = !!d.output && (ui.effectors.checked || !d.poser);
  if (d.poser) rooms.avatar.setJoints(d.poser.positions(i), d.bvhZSign);
  stage.dirty = true;
  // Readouts.
  ui.slider.value = String(i);
  if (!play.on) ui.slider.setAttribute('aria-valuetext', `frame ${i}, ${d.time[i].toFixed(2)} seconds`);  // for screen readers
  setReadout('ro-frame', i, `${i} of ${d.rows - 1}`);
  setReadout('ro-time', d.time[i], `${d.time[i].toFixed(3)} s`);
  const act = actAt(d, i);
  const state = d.stateOf ? d.stateNames[d.stateOf[i]] : '';
  const isCs = act && act.cs === i;
  setReadout('ro-action', act ? act.action : null, act ? act.action : 'n/a (needs the session)');
  setReadout('ro-state', isCs ? 'completion' : state, isCs ? 'completion state (CS)' : (state || 'n/a'));
  for (const who of ['avatar', 'user']) {
    const e = d[who];
    if (e) {
      setReadout(`ro-${who}-he`, e.he[i], fmt.deg(e.he[i]));
      setReadout(`ro-${who}-ve`, e.ve[i], fmt.deg(e.ve[i]));
      setReadout(`ro-${who}-pe`, e.pe[i], fmt.cm(e.pe[i]));
    } else {
      for (const k of ['he', 've', 'pe']) setReadout(`ro-${who}-${k}`, null, 'n/a');
    }
  }
  ui.clock.textContent = `${d.time[i].toFixed(2)} s / ${d.time[d.rows - 1].toFixed(2)} s, ${play.speed}x`;
  for (const p of plots) p.drawCursor(i);
}

function startPlay() {
  if (!data) return;
  if (frame >= data.rows - 1) setFrame(0);
  play.on = true; play.t0 = performance.now(); play.f0 = frame;
  stage.setPixelBudget(PLAYBACK_PIXELS);
  ui.play.textContent = '❚❚ pause'; ui.play.setAttribute('aria-label', 'Pause');
}
function pause() {
  play.on = false;
  if (stage) stage.setPixelBudget(null);
  ui.play.textContent = '▶ play'; ui.play.setAttribute('aria-label', 'Play');
}
function setSpeed(s) {
  if (play.on) { play.f0 = frame; play.t0 = performance.now(); }
  play.speed = s; ui.speed.value = String(s);
  if (data) setFrame(frame, true);
}

// ---- frame loop: playback advances with the clock, rendering only when something changed
const frameTimes = { last: 0, intervals: [], work: [] };
let readyMarked = false;
function tick(now) {
  const workStart = frameTimes.recording ? performance.now() : 0;
  if (play.on && data) {
    const f = play.f0 + Math.floor(((now - play.t0) / 1000) * data.fps * play.speed);
    if (f >= data.rows - 1) { setFrame(data.rows - 1); pause(); } else setFrame(f);
  }
  if (stage.dirty) stage.render();
  if (data && !readyMarked) {
    // Everything parsed, analysed and plotted, and the first frame's scene drawn.
    readyMarked = true;
    performance.mark('deixis-ready');
  }
  if (frameTimes.recording) {
    if (frameTimes.last) frameTimes.intervals.push(now - frameTimes.last);
    frameTimes.last = now;
    frameTimes.work.push(performance.now() - workStart);  // this page's own script time in the frame
  }
  requestAnimationFrame(tick);
}

// ---- inputs -----------------------------------------------------------------
function nextCs(dir) {
  if (!data || !data.completionFrames.length) return;
  const list = data.completionFrames;
  const f = dir > 0 ? list.find((x) => x > frame) : [...list].reverse().find((x) => x < frame);
  if (f !== undefined) { pause(); setFrame(f); }
}
function toggleMode(k) {
  const sel = k === 'user' ? ui.userMode : ui.avatarMode;
  sel.value = sel.value === 'orbit' ? 'eyes' : 'orbit';
  sel.dispatchEvent(new Event('change'));
}

function wire() {
  ui.play.addEventListener('click', () => (play.on ? pause() : startPlay()));
  ui.speed.addEventListener('change', () => setSpeed(Number(ui.speed.value)));
  ui.slider.addEventListener('input', () => { pause(); setFrame(Number(ui.slider.value)); });
  ui.layout.addEventListener('change', () => { stage.setLayout(ui.layout.value); labelStage(); });
  for (const [k, sel] of [['user', ui.userMode], ['avatar', ui.avatarMode]]) {
    sel.addEventListener('change', () => { stage.setMode(k, sel.value); labelStage(); setFrame(frame, true); });
  }
  ui.effectors.addEventListener('change', () => setFrame(frame, true));
  ui.help.addEventListener('click', () => { ui.helpPanel.hidden = !ui.helpPanel.hidden; ui.help.setAttribute('aria-expanded', String(!ui.helpPanel.hidden)); });
  document.addEventListener('keydown', (ev) => {
    if (ev.target instanceof HTMLInputElement && ev.target.type === 'text') return;
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
    const step = ev.shiftKey ? Math.round(data ? data.fps : 30) : 1;
    let handled = true;
    switch (ev.key) {
      case ' ': play.on ? pause() : startPlay(); break;
      case 'ArrowRight': pause(); setFrame(frame + step); break;
      case 'ArrowLeft': pause(); setFrame(frame - step); break;
      case 'Home': pause(); setFrame(0); break;
      case 'End': pause(); setFrame(data ? data.rows - 1 : 0); break;
      case ']': setSpeed([0.25, 0.5, 1, 2, 4].find((s) => s > play.speed) ?? 4); break;
      case '[': setSpeed([4, 2, 1, 0.5, 0.25].find((s) => s < play.speed) ?? 0.25); break;
      case 'c': nextCs(1); break;
      case 'C': nextCs(-1); break;
      case 'o': case 'O': ui.layout.value = ui.layout.value === 'side' ? 'overlay' : 'side'; stage.setLayout(ui.layout.value); labelStage(); break;
      case 'u': case 'U': toggleMode('user'); break;
      case 'a': case 'A': toggleMode('avatar'); break;
      case '?': ui.help.click(); break;
      default: handled = false;
    }
    if (handled) ev.preventDefault();
  });
  const readFiles = async (list) => loadTexts(await Promise.all([...list].map(async (f) => {
    try { return { name: f.name, text: await f.text() }; } catch (e) { return { name: f.name, text: null, error: String(e) }; }
  })));
  ui.file.addEventListener('change', () => { readFiles(ui.file.files); ui.file.value = ''; });
  window.addEventListener('dragover', (ev) => { ev.preventDefault(); ui.drop.hidden = false; });
  window.addEventListener('dragleave', (ev) => { if (ev.target === ui.drop || !ev.relatedTarget) ui.drop.hidden = true; });
  window.addEventListener('drop', (ev) => { ev.preventDefault(); ui.drop.hidden = true; if (ev.dataTransfer && ev.dataTransfer.files.length) readFiles(ev.dataTransfer.files); });
  window.addEventListener('resize', () => { for (const p of plots) p.resize(); drawMarks(); });
}

async function loadFromUrls(params) {
  const slots = { session: 'session', output: 'output', bvh: 'bvh', user_room: 'userRoom', avatar_room: 'avatarRoom' };
  const files = [];
  for (const [key, slot] of Object.entries(slots)) {
    const url = params.get(key);
    if (!url) continue;
    try {
      const r = await fetch(url);
      if (!r.ok) throw new Error(`HTTP ${r.status} ${r.statusText}`);
      files.push({ name: url, text: await r.text(), slot });
    } catch (e) { files.push({ name: url, text: null, error: `could not be fetched: ${e.message}` }); }
  }
  if (files.length) loadTexts(files);
}

function start() {
  buildPage();
  stage = new Stage(ui.stage);
  plots = [
    new Plot(ui.plots, 'avatar: horizontal ray error HE', '°', css(palette.head)),
    new Plot(ui.plots, 'avatar: vertical ray error VE', '°', css(palette.fingertip)),
    new Plot(ui.plots, 'avatar: fingertip to target', 'cm', css(palette.wrist), 100),
  ];
  for (const p of plots) p.onSeek = (f) => { pause(); setFrame(f); };
  wire();
  const params = new URLSearchParams(location.search);
  const n = (v) => (v === null || v === undefined || v === '' ? undefined : Number(v));
  const embedded = document.getElementById('deixis-data');
  if (embedded) {
    let doc = null;
    try { doc = JSON.parse(embedded.textContent); } catch (e) { showErrors([`the report's inlined data is damaged: ${e.message}`]); }
    performance.mark('deixis-json');
    if (doc) {
      loaded.title = doc.title || undefined;
      loaded.avatarYawDeg = n(doc.avatar_yaw_deg);
      loaded.userYawDeg = n(doc.user_yaw_deg);
      const files = [];
      for (const [key, slot] of [['session', 'session'], ['output', 'output'], ['bvh', 'bvh'], ['user_room', 'userRoom'], ['avatar_room', 'avatarRoom']]) {
        if (doc[key] && typeof doc[key].text === 'string' && doc[key].text.length) files.push({ name: doc[key].name || key, text: doc[key].text, slot });
      }
      loadTexts(files);
    }
  } else {
    loaded.avatarYawDeg = n(params.get('avatar_yaw'));
    loaded.userYawDeg = n(params.get('user_yaw'));
    loadFromUrls(params).then(() => { if (params.get('frame')) setFrame(Number(params.get('frame'))); });
  }
  const live = params.get('live');
  if (live) {
    const stream = new LiveStream(live, {
      onData: (parts) => { const keep = frame, follow = !data || frame >= data.rows - 1; Object.assign(loaded, parts); try { setData(buildDataset(loaded), true); setFrame(follow ? data.rows - 1 : keep, true); } catch (e) { showErrors([e.message]); } },
      onError: (msg) => showErrors([...errors.filter((e) => !e.startsWith('live')), msg]),
    });
    window.deixisLive = stream;
  }
  requestAnimationFrame(tick);
  // For tests and scripts: the page's state and controls. Positions are in the model's convention.
  window.deixisViewer = {
    get frame() { return frame; },
    get playing() { return play.on; },
    get rows() { return data ? data.rows : 0; },
    get errors() { return errors.slice(); },
    completionFrames: () => (data ? data.completionFrames.slice() : []),
    setFrame: (i) => { pause(); setFrame(i); stage.render(); },
    play: startPlay, pause, setSpeed,
    setOrbit: (k, p, t, fov) => { stage.setOrbit(k, p, t, fov); stage.render(); },
    viewport: (k) => { const v = stage.viewport(k), r = stage.renderer.domElement.getBoundingClientRect(); return v && { x: r.left + v.x, y: r.top + v.y, w: v.w, h: v.h }; },
    render: () => stage.render(),
    set playbackPixels(n) { PLAYBACK_PIXELS = n; },
    /// Starts (true) or stops (false) recording requestAnimationFrame intervals and the
    /// script time of each frame, in ms; returns {intervals, work} recorded so far.
    recordFrameTimes: (on) => {
      frameTimes.recording = on;
      if (on) { frameTimes.intervals = []; frameTimes.work = []; frameTimes.last = 0; }
      return { intervals: frameTimes.intervals.slice(), work: frameTimes.work.slice() };
    },
  };
}

start();
