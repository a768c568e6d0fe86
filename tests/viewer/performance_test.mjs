// Performance check (ctest label "performance"): a 10-minute session, 18,000
// frames at 30 fps (the demo session's acts repeated), retargeted by deixis
// and written as a report, loads in under 2 s (navigation start to the first
// frame drawn with all data parsed, analysed and plotted) and plays at 60 fps
// with no dropped frame in Chromium's frame timing (requestAnimationFrame
// timestamps: an interval over 1.5 refresh periods is a dropped frame).
import { mkdirSync, readFileSync, writeFileSync, appendFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { args, skipUnlessReady, openBrowser, run, Checks } from './support.mjs';

const a = args();
skipUnlessReady(a);
const out = a['out-dir'];
mkdirSync(out, { recursive: true });
const T = new Checks();
const FRAMES = 18000;

// The long session: the demo's rows repeated, frame and time renumbered.
const demo = readFileSync(path.join(a['source-dir'], 'examples', 'demo-session.csv'), 'utf8').trim().split('\n');
const header = demo[0].split(',');
const fi = header.indexOf('frame'), ti = header.indexOf('time');
const body = demo.slice(1);
const rows = [demo[0]];
for (let i = 0; i < FRAMES; ++i) {
  const f = body[i % body.length].split(',');
  f[fi] = String(i);
  f[ti] = String(i / 30);
  rows.push(f.join(','));
}
const session = path.join(out, 'long-session.csv');
writeFileSync(session, rows.join('\n') + '\n');
const output = path.join(out, 'long-avatar.csv'), bvh = path.join(out, 'long-avatar.bvh'), report = path.join(out, 'long-report.html');
run(a.deixis, ['retarget', '--bvh', bvh, '--out', output, session]);
run(a['make-report'], ['--session', session, '--output', output, '--bvh', bvh, '-o', report]);

const { page, log, close } = await openBrowser(a);
let loadMs = NaN, stats = null, stages = '';
try {
  await page.goto(`file://${path.resolve(report)}`);
  await page.waitForFunction(() => window.deixisViewer && window.deixisViewer.rows > 0, null, { timeout: 30000 });
  // The viewer marks 'deixis-ready' after parsing, analysis, plots and the first frame's scene.
  await page.waitForFunction(() => performance.getEntriesByName('deixis-ready').length > 0, null, { timeout: 30000 });
  const marks = await page.evaluate(() => Object.fromEntries(['deixis-json', 'deixis-parsed', 'deixis-analysed', 'deixis-plotted', 'deixis-ready']
    .map((k) => [k.slice(7), performance.getEntriesByName(k)[0].startTime])));
  loadMs = marks.ready;
  stages = `json_ms=${marks.json.toFixed(0)} parsed_ms=${marks.parsed.toFixed(0)} analysed_ms=${marks.analysed.toFixed(0)} ` +
    `plotted_ms=${marks.plotted.toFixed(0)} ready_ms=${marks.ready.toFixed(0)}`;
  console.log(`load stages from navigation start: ${stages}`);
  T.ok((await page.evaluate(() => window.deixisViewer.rows)) === FRAMES, `${FRAMES} frames loaded`);
  T.ok(loadMs < 2000, `loads in under 2 s (${loadMs.toFixed(0)} ms from navigation start)`);
  T.ok(log.errors.length === 0, 'no console error', log.errors.join(' | '));
  // Play 6 s at 1x from a completion state; drop the first second (warm-up).
  await page.evaluate(() => { window.deixisViewer.setFrame(1000); window.deixisViewer.recordFrameTimes(true); window.deixisViewer.play(); });
  await page.waitForTimeout(6000);
  const { intervals, work } = await page.evaluate(() => { const v = window.deixisViewer.recordFrameTimes(false); window.deixisViewer.pause(); return v; });
  const workSorted = work.slice(60).sort((x, y) => x - y);
  const frameNow = await page.evaluate(() => window.deixisViewer.frame);
  const steady = intervals.slice(60);
  const sorted = [...steady].sort((x, y) => x - y);
  const median = sorted[sorted.length >> 1];
  const period = 1000 / 60;
  const dropped = steady.filter((d) => d > 1.5 * period).length;
  stats = { frames: steady.length, median, p99: sorted[Math.floor(sorted.length * 0.99)], max: sorted[sorted.length - 1], dropped,
    workMedian: workSorted[workSorted.length >> 1], workMax: workSorted[workSorted.length - 1] };
  T.ok(frameNow > 1000 + 150, 'playback advanced (6 s at 30 fps: about 180 frames)', String(frameNow));
  T.ok(Math.abs(median - period) < 1.5, `frames come at 60 fps (median interval ${median.toFixed(2)} ms)`);
  T.ok(dropped === 0, `no dropped frame in ${steady.length} (worst interval ${stats.max.toFixed(2)} ms)`, `${dropped} intervals over ${(1.5 * period).toFixed(1)} ms`);
} finally {
  await close();
}
const load = os.loadavg().map((x) => x.toFixed(2)).join(' ');
const line = `${new Date().toISOString()} cores=${os.cpus().length} loadavg=${load} frames=${FRAMES} load_ms=${loadMs.toFixed(0)} play_frames=${stats && stats.frames} ` +
  `median_ms=${stats && stats.median.toFixed(2)} p99_ms=${stats && stats.p99.toFixed(2)} max_ms=${stats && stats.max.toFixed(2)} dropped=${stats && stats.dropped} ` +
  `script_median_ms=${stats && stats.workMedian.toFixed(2)} script_max_ms=${stats && stats.workMax.toFixed(2)} ${stages}\n`;
appendFileSync(path.join(out, 'performance.txt'), line);
console.log(line.trim());
T.finish();
