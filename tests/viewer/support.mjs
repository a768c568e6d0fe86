// Shared by the viewer's browser tests: arguments, the browser (Debian's
// chromium through playwright-core; nothing downloaded), an independent CSV
// reader and the geometry the tests use to check what the page shows. None of
// this imports the viewer's own code.
import { createRequire } from 'node:module';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import os from 'node:os';
import path from 'node:path';

export const SKIP = 77;

export function args() {
  const a = {};
  for (let i = 2; i < process.argv.length; i += 2) a[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
  for (const k of ['node-modules', 'chromium', 'deixis', 'make-report', 'source-dir', 'out-dir', 'viewer-js']) {
    if (!a[k]) { console.error(`missing --${k}`); process.exit(2); }
  }
  return a;
}

export function skipUnlessReady(a) {
  if (!existsSync(a.chromium)) { console.log(`SKIP: no chromium at ${a.chromium} (apt-get install chromium)`); process.exit(SKIP); }
  if (!existsSync(path.join(a['node-modules'], 'playwright-core'))) { console.log(`SKIP: no playwright-core in ${a['node-modules']}`); process.exit(SKIP); }
}

export const CHROMIUM_FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

/// A fresh browser profile; the page's console errors and any request that is not a file are recorded.
export async function openBrowser(a, viewport = { width: 1280, height: 860 }) {
  const { chromium } = createRequire(path.resolve(a['node-modules'], 'noop.js'))('playwright-core');
  const profile = mkdtempSync(path.join(os.tmpdir(), 'deixis-viewer-profile-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: a.chromium, headless: true, args: CHROMIUM_FLAGS, viewport, deviceScaleFactor: 1, timeout: 30000,
  });
  const log = { errors: [], requests: [], loopback: [] };
  context.on('page', (p) => watch(p, log));
  const page = context.pages()[0] || await context.newPage();
  watch(page, log);
  await context.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith('file:') || url.startsWith('data:') || url.startsWith('blob:')) return route.continue();
    if (url.startsWith('http://127.0.0.1:')) { log.loopback.push(url); return route.continue(); }  // the tests' own servers
    log.requests.push(url);
    return route.abort();
  });
  const close = async () => { await context.close(); rmSync(profile, { recursive: true, force: true }); };
  return { context, page, log, close };
}
function watch(page, log) {
  if (page.__watched) return;
  page.__watched = true;
  page.on('console', (m) => { if (m.type() === 'error') log.errors.push(m.text()); });
  page.on('pageerror', (e) => log.errors.push(`uncaught: ${e.message}`));
}

/// A CSV as {header, col(name) -> number[]}, read independently of the viewer.
export function readCsv(file) {
  const lines = readFileSync(file, 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const rows = lines.slice(1).map((l) => l.split(',').map(Number));
  return { header, rows: rows.length, col: (n) => { const k = header.indexOf(n); if (k < 0) throw new Error(`no column ${n}`); return rows.map((r) => r[k]); } };
}

export function run(cmd, argv) { return execFileSync(cmd, argv, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] }); }

/// The paper's ray errors in a root frame of yaw `yawDeg` (section 5.1.1), degrees, and the fingertip distance in metres.
export function rayErrorsAt(head, tip, target, yawDeg) {
  const a = (yawDeg * Math.PI) / 180;
  const toRoot = (v) => [v[0] * Math.cos(a) - v[2] * Math.sin(a), v[1], v[0] * Math.sin(a) + v[2] * Math.cos(a)];
  const ray = toRoot(tip.map((x, k) => x - head[k]));
  const want = toRoot(target.map((x, k) => x - head[k]));
  const wrap = (d) => { let x = d % 360; if (x > 180) x -= 360; if (x <= -180) x += 360; return x; };
  const deg = 180 / Math.PI;
  return {
    he: wrap((Math.atan2(ray[0], ray[2]) - Math.atan2(want[0], want[2])) * deg),
    ve: wrap((Math.atan2(ray[1], ray[2]) - Math.atan2(want[1], want[2])) * deg),
    pe: Math.hypot(tip[0] - target[0], tip[1] - target[1], tip[2] - target[2]),
  };
}

/// The BVH's joints (end sites included) at one frame, by its own forward kinematics.
export function bvhJoints(text, frame) {
  const lines = text.split('\n');
  const joints = [];
  const stack = [];
  let m = 0;
  for (; m < lines.length; ++m) {
    const t = lines[m].trim().split(/\s+/);
    if (t[0] === 'ROOT' || t[0] === 'JOINT' || t[0] === 'End') {
      joints.push({ name: t[0] === 'End' ? `${joints[stack[stack.length - 1]].name}_end` : t[1], parent: stack.length ? stack[stack.length - 1] : -1, channels: [] });
    } else if (t[0] === '{') stack.push(joints.length - 1);
    else if (t[0] === '}') stack.pop();
    else if (t[0] === 'OFFSET') joints[joints.length - 1].offset = t.slice(1, 4).map(Number);
    else if (t[0] === 'CHANNELS') joints[joints.length - 1].channels = t.slice(2);
    else if (t[0] === 'MOTION') break;
  }
  const values = lines[m + 3 + frame].trim().split(/\s+/).map(Number);
  let k = 0;
  const matmul = (A, B) => A.map((row) => [0, 1, 2].map((c) => row[0] * B[0][c] + row[1] * B[1][c] + row[2] * B[2][c]));
  const rot = (axis, d) => {
    const c = Math.cos((d * Math.PI) / 180), s = Math.sin((d * Math.PI) / 180);
    if (axis === 'X') return [[1, 0, 0], [0, c, -s], [0, s, c]];
    if (axis === 'Y') return [[c, 0, s], [0, 1, 0], [-s, 0, c]];
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]];
  };
  for (const j of joints) {
    let R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
    const t = j.offset.slice();
    for (const ch of j.channels) {
      const v = values[k++];
      if (ch.endsWith('position')) t['XYZ'.indexOf(ch[0])] = v; else R = matmul(R, rot(ch[0], v));
    }
    if (j.parent < 0) { j.R = R; j.p = t; } else {
      const P = joints[j.parent];
      j.p = [0, 1, 2].map((r) => P.p[r] + P.R[r][0] * t[0] + P.R[r][1] * t[1] + P.R[r][2] * t[2]);
      j.R = matmul(P.R, R);
    }
  }
  return joints;
}

/// Projects a model-convention point (left-handed, z forward) to CSS pixels of a
/// viewport, for a camera at `eye` looking at `at` with up +y and vertical fov `fovDeg`.
export function project(p, eye, at, fovDeg, vp) {
  // A left-handed look-at: forward f, right r = up x f, up u = f x r.
  const sub = (a, b) => a.map((x, k) => x - b[k]);
  const norm = (v) => { const l = Math.hypot(...v); return v.map((x) => x / l); };
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const f = norm(sub(at, eye));
  const r = norm(cross([0, 1, 0], f));
  const u = cross(f, r);
  const d = sub(p, eye);
  const x = dot(d, r), y = dot(d, u), z = dot(d, f);
  const t = Math.tan((fovDeg * Math.PI) / 360);
  const aspect = vp.w / vp.h;
  return { x: vp.x + (0.5 + (0.5 * x) / (z * t * aspect)) * vp.w, y: vp.y + (0.5 - (0.5 * y) / (z * t)) * vp.h, depth: z };
}

/// Test bookkeeping: named checks, a summary line ctest can read, the exit code.
export class Checks {
  constructor() { this.passed = 0; this.failed = 0; }
  ok(cond, what, detail = '') {
    if (cond) { this.passed += 1; console.log(`ok    ${what}`); } else { this.failed += 1; console.log(`FAIL  ${what}${detail ? ': ' + detail : ''}`); }
    return cond;
  }
  near(a, b, tol, what) { return this.ok(Math.abs(a - b) <= tol, what, `${a} vs ${b} (tolerance ${tol})`); }
  finish() { console.log(`${this.passed} passed, ${this.failed} failed`); process.exit(this.failed ? 1 : 0); }
}
