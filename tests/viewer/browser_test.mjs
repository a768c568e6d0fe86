// The viewer in a real browser (Debian's chromium, headless, through
// playwright-core): the demo report loads with no console error and no
// network request; a screenshot at a completion state shows the avatar's
// skeleton where its joints project (computed here from the BVH and the
// camera); the readouts at frame 0, the first completion state and the last
// equal values computed here from the CSVs; scrubbing, keys, play and pause
// change the frame; damaged files give a visible error naming file and line;
// a live stream over WebSocket (loopback) is shown as it arrives.
// Screenshots are kept in --out-dir. Exit 77 (skipped) without chromium.
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import http from 'node:http';
import crypto from 'node:crypto';
import path from 'node:path';
import { args, skipUnlessReady, openBrowser, readCsv, run, rayErrorsAt, bvhJoints, project, Checks } from './support.mjs';

const a = args();
skipUnlessReady(a);
const out = a['out-dir'];
mkdirSync(out, { recursive: true });
const T = new Checks();
const fileUrl = (p) => `file://${path.resolve(p)}`;

// ---- the demo report, as the README's first command writes it ---------------
const session = path.join(a['source-dir'], 'examples', 'demo-session.csv');
const outputCsv = path.join(out, 'demo-avatar.csv'), bvhFile = path.join(out, 'demo-avatar.bvh');
run(a.deixis, ['retarget', '--bvh', bvhFile, '--out', outputCsv, session]);
const report = path.join(out, 'demo-report.html');
run(a['make-report'], ['--session', session, '--output', outputCsv, '--bvh', bvhFile, '-o', report]);

const S = readCsv(session), O = readCsv(outputCsv);
const n = S.rows;
const v3 = (C, p, i, sfx = ['_px', '_py', '_pz']) => sfx.map((s) => C.col(p + s)[i]);
const userHead0 = v3(S, 'head', 0);
// The user's root yaw: the first frame's head heading (deixis retarget's default).
const q0 = ['x', 'y', 'z', 'w'].map((k) => S.col(`head_q${k}`)[0]);
const userYaw = (Math.atan2(2 * (q0[0] * q0[2] + q0[3] * q0[1]), 1 - 2 * (q0[0] * q0[0] + q0[1] * q0[1])) * 180) / Math.PI;

// The first completion state, by its definition (paper, section 3.1): pointing,
// the fingertip on the eye-target line. The middle of the first run of frames
// where it lies within 0.01 degrees of that line.
function firstCompletionState() {
  const deg = (i) => {
    const h = v3(S, 'head', i), t = v3(S, 'tip', i), g = v3(S, 'user_target', i, ['_x', '_y', '_z']);
    const e = t.map((x, k) => x - h[k]), w = g.map((x, k) => x - h[k]);
    const c = (e[0] * w[0] + e[1] * w[1] + e[2] * w[2]) / (Math.hypot(...e) * Math.hypot(...w));
    return (Math.acos(Math.min(1, c)) * 180) / Math.PI;
  };
  let i = 0;
  while (i < n && deg(i) > 0.01) ++i;
  let j = i;
  while (j < n && deg(j) <= 0.01) ++j;
  return (i + j - 1) >> 1;
}
const cs0 = firstCompletionState();

function expected(i) {
  const avatar = rayErrorsAt(v3(O, 'head', i), v3(O, 'tip', i), v3(S, 'avatar_target', i, ['_x', '_y', '_z']), 0);
  const user = rayErrorsAt(v3(S, 'head', i), v3(S, 'tip', i), v3(S, 'user_target', i, ['_x', '_y', '_z']), userYaw);
  return { avatar, user };
}

const { page, log, close } = await openBrowser(a);
try {
  await page.goto(fileUrl(report));
  await page.waitForFunction(() => window.deixisViewer && window.deixisViewer.rows > 0, null, { timeout: 30000 });
  await page.waitForTimeout(300);
  T.ok(log.errors.length === 0, 'the demo report loads with no console error', log.errors.join(' | '));
  T.ok(log.requests.length === 0, 'the report makes no network request', log.requests.join(' '));
  T.ok(await page.isHidden('#error'), 'no error message is shown');
  T.ok((await page.evaluate(() => window.deixisViewer.rows)) === n, `all ${n} frames are loaded`);

  // ---- readouts at frame 0, the first completion state, the last frame
  const viewerCs = await page.evaluate(() => window.deixisViewer.completionFrames());
  T.ok(viewerCs[0] === cs0, `the first completion state is frame ${cs0}`, `viewer: ${viewerCs[0]}`);
  T.ok(viewerCs.length === 5, 'the demo session has five completion states marked', String(viewerCs));
  for (const i of [0, cs0, n - 1]) {
    await page.evaluate((f) => window.deixisViewer.setFrame(f), i);
    const e = expected(i);
    const read = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#readouts td')].map((td) => [td.id, [td.textContent, td.dataset.value]])));
    T.ok(read['ro-frame'][0] === `${i} of ${n - 1}`, `frame ${i}: frame readout`, read['ro-frame'][0]);
    T.ok(read['ro-time'][0] === `${S.col('time')[i].toFixed(3)} s`, `frame ${i}: time readout with unit`, read['ro-time'][0]);
    for (const who of ['avatar', 'user']) {
      for (const [k, unit, scale] of [['he', '°', 1], ['ve', '°', 1], ['pe', ' cm', 100]]) {
        const [text, value] = read[`ro-${who}-${k}`];
        const want = e[who][k];
        const shown = ((x) => (x === '-0.00' ? '0.00' : x))((want * scale).toFixed(2));
        T.near(Number(value), want, 1e-9, `frame ${i}: ${who} ${k} = ${want.toFixed(4)}`);
        T.ok(text === `${shown}${unit}`, `frame ${i}: ${who} ${k} shown as ${shown}${unit}`, text);
      }
    }
    if (i === cs0) {
      T.ok(read['ro-state'][1] === 'completion', `frame ${i}: state is the completion state`, read['ro-state'][0]);
      const dist = Math.hypot(...v3(S, 'user_target', i, ['_x', '_y', '_z']).map((x, k) => x - userHead0[k]));
      T.ok(read['ro-action'][0] === (dist < 0.8 ? 'touching' : 'pointing'), `frame ${i}: action ${read['ro-action'][0]}`);
    }
  }

  // ---- the skeleton where its joints project
  const f = cs0;
  await page.evaluate((i) => window.deixisViewer.setFrame(i), f);
  await page.uncheck('#show-effectors');
  const head = v3(O, 'head', f);
  const eye = [head[0] + 1.1, head[1] + 0.25, head[2] - 2.2], at = [head[0], head[1] - 0.45, head[2] + 0.2], fov = 50;
  await page.evaluate(([e, t, fv]) => window.deixisViewer.setOrbit('avatar', e, t, fv), [eye, at, fov]);
  const vp = await page.evaluate(() => window.deixisViewer.viewport('avatar'));
  const shot = path.join(out, 'viewer-skeleton-frame.png');
  const png = await page.screenshot({ path: shot });
  const joints = bvhJoints(readFileSync(bvhFile, 'utf8'), f);
  // The test's kinematics meet the CSV's solved head and fingertip (the BVH has the CSV's axes).
  const ikTip = v3(O, 'ik_tip', f), ikHead = v3(O, 'ik_head', f);
  const nearest = (p) => Math.min(...joints.map((j) => Math.hypot(j.p[0] - p[0], j.p[1] - p[1], j.p[2] - p[2])));
  T.ok(nearest(ikTip) < 1e-3 && nearest(ikHead) < 1e-3, 'the BVH joints (this test\'s kinematics) meet the CSV\'s ik_tip and ik_head within 1 mm');
  const pixels = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    return { w: img.width, h: img.height, data: Array.from(g.getImageData(0, 0, img.width, img.height).data) };
  }, png.toString('base64'));
  const rgb = (x, y) => { const k = 4 * (Math.round(y) * pixels.w + Math.round(x)); return pixels.data.slice(k, k + 3); };
  const isColor = (c, want, tol = 10) => c.every((v, k) => Math.abs(v - want[k]) <= tol);
  const skeleton = [0x56, 0xb4, 0xe9], background = [0xf2, 0xf2, 0xf2];
  let hits = 0;
  const projected = joints.map((j) => project(j.p, eye, at, fov, vp));
  for (let k = 0; k < joints.length; ++k) {
    const p = projected[k];
    const inside = p.depth > 0 && p.x > vp.x && p.x < vp.x + vp.w && p.y > vp.y && p.y < vp.y + vp.h;
    // The joint's sphere (2.5 cm) covers a few pixels around the projected centre.
    const hit = inside && isColor(rgb(p.x, p.y), skeleton);
    hits += hit ? 1 : 0;
    if (!hit) console.log(`      joint ${joints[k].name} at (${p.x.toFixed(1)}, ${p.y.toFixed(1)}) px: rgb ${rgb(p.x, p.y)}`);
  }
  T.ok(hits === joints.length, `the skeleton's colour at all ${joints.length} projected joints of frame ${f}`, `${hits} of ${joints.length}`);
  // Not blank, and the skeleton is where the joints are, not everywhere: far from every joint the background shows.
  let skeletonPixels = 0, farSkeleton = 0, samples = 0;
  for (let y = vp.y + 2; y < vp.y + vp.h - 2; y += 3) {
    for (let x = vp.x + 2; x < vp.x + vp.w - 2; x += 3) {
      if (!isColor(rgb(x, y), skeleton)) continue;
      skeletonPixels += 1;
      const d = Math.min(...projected.map((p) => Math.hypot(p.x - x, p.y - y)));
      if (d > 60) farSkeleton += 1;
      samples += 1;
    }
  }
  T.ok(skeletonPixels > 50, 'the screenshot is not blank: the skeleton covers many pixels', `${skeletonPixels} samples`);
  T.ok(farSkeleton === 0, 'no skeleton-coloured pixel lies more than 60 px from every projected joint', `${farSkeleton} of ${samples}`);
  T.ok(isColor(rgb(vp.x + 5, vp.y + vp.h - 5), [0xf2, 0xf2, 0xf2], 40) || isColor(rgb(vp.x + vp.w - 5, vp.y + 30), background), 'the background shows away from the avatar');
  await page.check('#show-effectors');

  // ---- scrubbing, keys, play and pause change the frame
  const frameNow = () => page.evaluate(() => window.deixisViewer.frame);
  await page.evaluate(() => window.deixisViewer.setFrame(100));
  await page.focus('#scrub');
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  T.ok((await frameNow()) === 102, 'ArrowRight steps one frame', String(await frameNow()));
  await page.keyboard.press('Shift+ArrowLeft');
  T.ok((await frameNow()) === 72, 'Shift+ArrowLeft goes back one second (30 frames)', String(await frameNow()));
  await page.keyboard.press('End');
  T.ok((await frameNow()) === n - 1, 'End goes to the last frame');
  await page.keyboard.press('Home');
  T.ok((await frameNow()) === 0, 'Home goes to the first frame');
  await page.keyboard.press('c');
  T.ok((await frameNow()) === cs0, 'C goes to the next completion state', String(await frameNow()));
  const box = await page.locator('#scrub').boundingBox();
  await page.mouse.click(box.x + box.width * 0.75, box.y + box.height / 2);
  const clicked = await frameNow();
  T.ok(Math.abs(clicked - 0.75 * (n - 1)) < 0.03 * n, 'a click on the timeline at 3/4 scrubs there', String(clicked));
  await page.evaluate(() => window.deixisViewer.setFrame(10));
  await page.click('#play');
  await page.waitForTimeout(700);
  const played = await frameNow();
  T.ok(played > 20 && (await page.evaluate(() => window.deixisViewer.playing)), 'play advances the frame (0.7 s at 30 fps: about 21 frames)', String(played));
  await page.click('#play');
  const paused = await frameNow();
  await page.waitForTimeout(400);
  T.ok((await frameNow()) === paused, 'pause holds the frame', `${paused} then ${await frameNow()}`);
  await page.keyboard.press(' ');
  await page.waitForTimeout(400);
  T.ok((await frameNow()) > paused, 'Space plays', String(await frameNow()));
  await page.keyboard.press(' ');
  // Plots: the number under the mouse.
  const plot = await page.locator('.plot canvas').first().boundingBox();
  await page.mouse.move(plot.x + plot.width / 2, plot.y + plot.height / 2);
  const hover = await page.locator('.plot-hover').first().textContent();
  T.ok(/^t \d+\.\d\d s, frame \d+: -?\d+\.\d\d °$/.test(hover), 'the plot shows the number under the mouse, with units', hover);
  await page.evaluate(() => window.deixisViewer.setFrame(200));
  await page.selectOption('#avatar-camera', 'eyes');
  await page.selectOption('#user-camera', 'eyes');
  await page.screenshot({ path: path.join(out, 'viewer-egocentric.png') });
  await page.selectOption('#layout', 'overlay');
  await page.selectOption('#avatar-camera', 'orbit');
  await page.screenshot({ path: path.join(out, 'viewer-overlay.png') });
  T.ok(log.errors.length === 0, 'no console error after scrubbing, playing and switching views', log.errors.join(' | '));

  // ---- damaged files: a visible message naming the file and the place
  const lines = readFileSync(outputCsv, 'utf8').split('\n');
  const cutLine = 301;  // the file's line number where it is cut (mid-row)
  const truncated = path.join(out, 'truncated-avatar.csv');
  writeFileSync(truncated, lines.slice(0, cutLine - 1).join('\n') + '\n' + lines[cutLine - 1].slice(0, 40));
  const badReport = path.join(out, 'truncated-report.html');
  run(a['make-report'], ['--session', session, '--output', truncated, '-o', badReport]);
  await page.goto(fileUrl(badReport));
  await page.waitForSelector('#error:not([hidden])', { timeout: 30000 });
  const msg = await page.locator('#error').textContent();
  T.ok(msg.includes('truncated-avatar.csv') && msg.includes(`line ${cutLine}`) && msg.includes('truncated'),
    'a truncated output CSV: a visible error naming the file, line and the cut', msg);
  const errBox = await page.locator('#error').boundingBox();
  T.ok(errBox && errBox.height > 10 && errBox.width > 200, 'the error message is visible on the page');
  T.ok((await page.evaluate(() => window.deixisViewer.rows)) === n, 'the session still shows beside the error');
  await page.screenshot({ path: path.join(out, 'viewer-truncated-error.png') });

  await page.goto(fileUrl(report));
  await page.waitForFunction(() => window.deixisViewer && window.deixisViewer.rows > 0);
  const sessionLines = readFileSync(session, 'utf8').split('\n');
  const fields = sessionLines[41].split(',');
  fields[10] = 'nan';
  sessionLines[41] = fields.join(',');
  const nanFile = path.join(out, 'nan-session.csv');
  writeFileSync(nanFile, sessionLines.join('\n'));
  const brokenBvh = path.join(out, 'broken.bvh');
  writeFileSync(brokenBvh, readFileSync(bvhFile, 'utf8').split('\n').slice(0, 140).join('\n'));
  const brokenRoom = path.join(out, 'broken-avatar-room.json');
  writeFileSync(brokenRoom, JSON.stringify({ format: 'deixis-room', version: 1, placement: { position: [0, 0, 0] }, objects: [{ id: 'tv', label: 'tv', position: [1, 1, 2] }] }));
  await page.setInputFiles('#file-input', [nanFile, brokenBvh, brokenRoom]);
  await page.waitForSelector('#error:not([hidden])');
  const msg2 = await page.locator('#error').textContent();
  T.ok(msg2.includes('nan-session.csv, line 42, column 11 (hand_py)') && msg2.includes("'nan' is not a finite number"), 'a NaN in a session CSV: file, line and column named', msg2);
  T.ok(msg2.includes('broken.bvh') && msg2.includes('truncated'), 'a truncated BVH: named as truncated', msg2);
  T.ok(msg2.includes('broken-avatar-room.json, objects[0].box: missing'), 'a room without its box: the field named', msg2);
  T.ok((await page.evaluate(() => window.deixisViewer.rows)) === n, 'what was loaded before stays loaded');
  const garbage = path.join(out, 'garbage.csv');
  writeFileSync(garbage, Buffer.from([0x00, 0xff, 0x13, 0x37, 0x0a, 0x00]));
  await page.setInputFiles('#file-input', [garbage]);
  await page.waitForFunction(() => document.getElementById('error').textContent.includes('garbage.csv'));
  T.ok(true, 'a binary file gives a message naming it');

  // ---- room descriptions: drawn without errors
  const room = path.join(out, 'test-avatar-room.json');
  writeFileSync(room, JSON.stringify({
    format: 'deixis-room', version: 1, name: 'test room', placement: { position: [0, 0, 0], yaw_deg: 0 },
    objects: [{ id: 'tv', label: 'tv', position: [1.25, 0.3, 2.17], box: { size: [1.2, 0.7, 0.08] }, pointable: true },
      { id: 'table', label: 'table', position: [0.4, -0.9, 0.6], box: { size: [0.8, 0.05, 0.6], yaw_deg: 20 }, touchable: true }],
  }));
  await page.setInputFiles('#file-input', [room]);
  await page.waitForFunction(() => document.getElementById('error').hidden);
  T.ok(true, 'a room description loads with no error');
  await page.evaluate((i) => window.deixisViewer.setFrame(i), cs0);
  await page.mouse.move(0, 0);
  await page.screenshot({ path: path.join(out, 'viewer-room.png') });  // the one in viewer/README.md
} finally {
  await close();
}

// ---- targets inferred from the demo rooms: a session without target columns
{
  const userRoom = path.join(a['source-dir'], 'examples', 'demo-user-room.json');
  const avatarRoom = path.join(a['source-dir'], 'examples', 'demo-avatar-room.json');
  const lines = readFileSync(session, 'utf8').trim().split('\n');
  const keep = lines[0].split(',').map((c, k) => (c.includes('target') ? -1 : k)).filter((k) => k >= 0);
  const tracking = path.join(out, 'tracking-only.csv');
  writeFileSync(tracking, lines.map((l) => { const f = l.split(','); return keep.map((k) => f[k]).join(','); }).join('\n') + '\n');
  const inferredCsv = path.join(out, 'inferred-avatar.csv'), inferredReport = path.join(out, 'inferred-report.html');
  run(a.deixis, ['retarget', '--user-room', userRoom, '--avatar-room', avatarRoom, '--out', inferredCsv, tracking]);
  run(a['make-report'], ['--session', tracking, '--output', inferredCsv, '--user-room', userRoom, '--avatar-room', avatarRoom, '-o', inferredReport]);
  const I = readCsv(inferredCsv);
  const ids = readFileSync(inferredCsv, 'utf8').trim().split('\n').slice(1).map((l) => l.split(',')[I.header.indexOf('target_avatar_id')]);
  const rooms = JSON.parse(readFileSync(avatarRoom, 'utf8'));
  const f = ids.findIndex((id) => id);  // the first frame with an inferred target
  const { page, log, close } = await openBrowser(a);
  try {
    await page.goto(fileUrl(inferredReport));
    await page.waitForFunction(() => window.deixisViewer && window.deixisViewer.rows > 0, null, { timeout: 30000 });
    T.ok(await page.isHidden('#error'), 'a session with inferred targets and its rooms: no error', await page.locator('#error').textContent());
    T.ok(f >= 0, `deixis inferred a target (first at frame ${f}: '${ids[f]}')`);
    if (f >= 0) {
      await page.evaluate((i) => window.deixisViewer.setFrame(i), f);
      const target = rooms.objects.find((o) => o.id === ids[f]).position;
      const e = rayErrorsAt(v3(I, 'head', f), v3(I, 'tip', f), target, rooms.placement.yaw_deg || 0);
      const v = Number(await page.locator('#ro-avatar-pe').getAttribute('data-value'));
      T.near(v, e.pe, 1e-9, `frame ${f}: the avatar's distance to '${ids[f]}' (its room's position) is ${(e.pe * 100).toFixed(2)} cm`);
    }
    T.ok(log.errors.length === 0, 'no console error', log.errors.join(' | '));
  } finally {
    await close();
  }
}

// ---- by URL (a loopback HTTP server started here) and by drag-and-drop
{
  const files = { '/session.csv': session, '/avatar.csv': outputCsv, '/avatar.bvh': bvhFile, '/viewer.js': a['viewer-js'] };
  const server = http.createServer((req, res) => {
    const u = new URL(req.url, 'http://127.0.0.1');
    if (u.pathname === '/') { res.writeHead(200, { 'content-type': 'text/html' }); res.end('<!doctype html><meta charset="utf-8"><title>url</title><body><script src="/viewer.js"></script>'); return; }
    const f = files[u.pathname];
    if (!f) { res.writeHead(404); res.end('not here'); return; }
    res.writeHead(200); res.end(readFileSync(f));
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const stopBy = setTimeout(() => server.close(), 60000);  // stops by itself
  const base = `http://127.0.0.1:${server.address().port}`;
  const { page, log, close } = await openBrowser(a);
  try {
    await page.goto(`${base}/?session=/session.csv&output=/avatar.csv&bvh=/avatar.bvh&frame=${cs0}`);
    await page.waitForFunction((k) => window.deixisViewer && window.deixisViewer.rows === k && window.deixisViewer.frame > 0, n, { timeout: 30000 });
    T.ok((await page.evaluate(() => window.deixisViewer.frame)) === cs0, `files by URL load, and ?frame=${cs0} opens there`);
    await page.goto(`${base}/?session=/session.csv&output=/missing.csv`);
    await page.waitForSelector('#error:not([hidden])', { timeout: 30000 });
    T.ok((await page.locator('#error').textContent()).includes('/missing.csv: could not be fetched: HTTP 404'), 'a URL that fails is named, with its HTTP status');
    // Drag-and-drop: a drop event carrying the three files.
    await page.goto(`${base}/`);
    await page.waitForFunction(() => window.deixisViewer);
    const texts = [['demo-session.csv', readFileSync(session, 'utf8')], ['demo-avatar.csv', readFileSync(outputCsv, 'utf8')], ['demo-avatar.bvh', readFileSync(bvhFile, 'utf8')]];
    await page.evaluate((list) => {
      const dt = new DataTransfer();
      for (const [name, text] of list) dt.items.add(new File([text], name));
      window.dispatchEvent(new DragEvent('dragover', { dataTransfer: dt, bubbles: true, cancelable: true }));
      window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    }, texts);
    await page.waitForFunction((k) => window.deixisViewer.rows === k, n, { timeout: 30000 });
    T.ok(await page.isHidden('#drop'), `dropped files load (${n} frames) and the drop overlay goes away`);
    T.ok(log.errors.filter((e) => !e.includes('404')).length === 0, 'no console error but the 404 asked for', log.errors.join(' | '));
    T.ok(log.requests.length === 0, 'no request beyond the loopback server', log.requests.join(' '));
  } finally {
    await close();
    clearTimeout(stopBy);
    server.close();
  }
}

// ---- a live stream: a WebSocket server on loopback sends the demo's first 90 frames
{
  const frames = 90;
  const sock = new Set();
  const server = http.createServer((req, res) => { res.writeHead(404); res.end(); });
  const send = (s, text) => {
    const body = Buffer.from(text);
    const head = body.length < 126 ? Buffer.from([0x81, body.length]) : Buffer.from([0x81, 126, body.length >> 8, body.length & 255]);
    s.write(Buffer.concat([head, body]));
  };
  server.on('upgrade', (req, s) => {
    const accept = crypto.createHash('sha1').update(req.headers['sec-websocket-key'] + '258EAFA5-E914-47DA-95CA-C5AB0DC85B11').digest('base64');
    s.write(`HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: ${accept}\r\n\r\n`);
    sock.add(s);
    s.on('error', () => {});
    if (req.url.includes('deixisd')) {
      // deixisd's renderer messages (service/daemon/render_packet.cpp): the avatar alone, then a normal close.
      for (let i = 0; i < 60; ++i) {
        const pose = (p) => ({ p: v3(O, p, i), q: ['x', 'y', 'z', 'w'].map((k) => O.col(`${p}_q${k}`)[i]) });
        send(s, JSON.stringify({ v: 1, type: 'avatar', site: 2, seq: i + 1, frame: i, state: 'live', t: 100 + i / 30, source_t: i / 30,
          action: 'pointing', head: pose('head'), hand: pose('hand'), tip: v3(O, 'tip', i), root: { p: [0, 0, 0], q: [0, 0, 0, 1] },
          ik_tip: v3(O, 'ik_tip', i), ik_head: v3(O, 'ik_head', i), joints: [] }));
        if (i === 10) send(s, JSON.stringify({ v: 1, type: 'avatar', site: 3, seq: 1, frame: 0, t: 1, head: pose('head'), hand: pose('hand'), tip: [9, 9, 9] }));
      }
      s.write(Buffer.from([0x88, 2, 0x03, 0xe8]));
      return;
    }
    for (let i = 0; i < frames; ++i) {
      const pose = (C, p) => ({ p: v3(C, p, i), q: ['x', 'y', 'z', 'w'].map((k) => C.col(`${p}_q${k}`)[i]) });
      send(s, JSON.stringify({
        type: 'frame', frame: i, time: S.col('time')[i],
        user: { head: pose(S, 'head'), hand: pose(S, 'hand'), tip: v3(S, 'tip', i), target: v3(S, 'user_target', i, ['_x', '_y', '_z']) },
        avatar: { head: pose(O, 'head'), hand: pose(O, 'hand'), tip: v3(O, 'tip', i), target: v3(S, 'avatar_target', i, ['_x', '_y', '_z']) },
      }));
    }
    send(s, JSON.stringify({ type: 'end' }));
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const stopBy = setTimeout(() => { for (const s of sock) s.destroy(); server.close(); }, 60000);  // stops by itself
  const port = server.address().port;
  const page2 = path.join(out, 'live.html');
  writeFileSync(page2, `<!doctype html><meta charset="utf-8"><title>live</title><body><script src="${fileUrl(a['viewer-js'])}"></script>`);
  const { page, log, close } = await openBrowser(a);
  try {
    await page.goto(`${fileUrl(page2)}?live=ws://127.0.0.1:${port}/`);
    await page.waitForFunction((k) => window.deixisViewer && window.deixisViewer.rows === k, frames, { timeout: 30000 });
    T.ok(true, `a live stream of ${frames} frames is shown as it arrives`);
    const e = expected(frames - 1);
    const v = Number(await page.locator('#ro-avatar-he').getAttribute('data-value'));
    T.near(v, e.avatar.he, 1e-9, 'the live view follows the newest frame, with its readouts');
    T.ok(log.errors.length === 0, 'no console error in the live view', log.errors.join(' | '));
    await page.goto(`${fileUrl(page2)}?live=ws://127.0.0.1:${port}/deixisd`);
    await page.waitForFunction(() => window.deixisViewer && window.deixisViewer.rows === 60, null, { timeout: 30000 });
    T.ok(true, "deixisd's avatar messages: 60 frames of the first site shown (another site's ignored)");
    await page.evaluate(() => window.deixisViewer.setFrame(59));
    T.ok((await page.locator('#ro-time').textContent()) === `${(100 + 59 / 30).toFixed(3)} s`, 'their display time is the timeline');
    T.ok(await page.isHidden('#error'), 'a normal close shows no error', await page.locator('#error').textContent());
  } finally {
    await close();
    clearTimeout(stopBy);
    for (const s of sock) s.destroy();
    server.close();
  }
}
T.finish();
