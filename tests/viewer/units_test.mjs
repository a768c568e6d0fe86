// The viewer's readers and measures in node (no browser), on analytic cases:
// exact decimals, CSV and BVH errors naming the place, forward kinematics of
// a chain turned by known angles, the ray errors of known directions, the
// acts and completion states of a constructed motion.
import test from 'node:test';
import assert from 'node:assert/strict';
import { plainDecimal } from '../../viewer/src/numbers.js';
import { parseCsv, csvKind, SESSION_REQUIRED, SESSION_TRACKING, OUTPUT_REQUIRED } from '../../viewer/src/csv.js';
import { parseBvh, BvhPoser } from '../../viewer/src/bvh.js';
import { rayErrors, headingDeg, deicticActs } from '../../viewer/src/analysis.js';
import { parseRoom } from '../../viewer/src/room.js';
import { buildDataset } from '../../viewer/src/dataset.js';

test('plain decimals are the doubles Number() gives; other forms are left to Number()', () => {
  for (const s of ['0', '-0.5', '0.219999999', '1.60000002', '-123.456789', '+7.25', '999999999999999', '0.000001']) {
    assert.equal(plainDecimal(s, 0, s.length), Number(s), s);
  }
  let seed = 1;
  const rnd = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
  for (let i = 0; i < 20000; ++i) {
    const s = ((rnd() - 0.5) * 10 ** Math.floor(rnd() * 9)).toFixed(Math.floor(rnd() * 10));
    const v = plainDecimal(s, 0, s.length);
    if (v !== undefined) assert.equal(v, Number(s), s);
  }
  for (const s of ['1e-5', '', '-', '.', '1.2.3', 'nan', '0x10', '1234567890123456', ' 1']) assert.equal(plainDecimal(s, 0, s.length), undefined, s);
});

const header = SESSION_REQUIRED.join(',');
const row = (t, over = {}) => SESSION_REQUIRED.map((c) => (c in over ? over[c] : c === 'time' ? t : c.endsWith('_qw') ? 1 : c.includes('_q') ? 0 : 0.5)).join(',');

test('CSV: columns by name in any order; errors name file, line and column', () => {
  const text = `${header}\n${row(0)}\n${row(1 / 30)}\n`;
  assert.equal(csvKind(text), 'session');
  const s = parseCsv(text, 'a.csv', SESSION_REQUIRED);
  assert.equal(s.rows, 2);
  assert.equal(s.columns.time[1], 1 / 30);
  const reversed = [...SESSION_REQUIRED].reverse();
  const r = parseCsv(`${reversed.join(',')},extra\n${reversed.map((c) => (c === 'time' ? 0 : c === 'tip_px' ? 0.25 : c.endsWith('_qw') ? 1 : 0)).join(',')},x\n`, 'b.csv', SESSION_REQUIRED);
  assert.equal(r.columns.tip_px[0], 0.25);
  const col = SESSION_REQUIRED.indexOf('hand_py') + 1;
  assert.throws(() => parseCsv(`${header}\n${row(0)}\n${row(1, { hand_py: 'nan' })}\n`, 'c.csv', SESSION_REQUIRED),
    { message: `c.csv, line 3, column ${col} (hand_py): 'nan' is not a finite number` });
  assert.throws(() => parseCsv(`${header}\n${row(0, { tip_pz: '' })}\n`, 'd.csv', SESSION_REQUIRED), /d\.csv, line 2, column \d+ \(tip_pz\): empty field/);
  assert.throws(() => parseCsv(`${header}\n${row(0)}\n0,1,2`, 'e.csv', SESSION_REQUIRED), /e\.csv, line 3: truncated: 3 fields, the header has 24/);
  assert.throws(() => parseCsv(`${header}\n${row(1)}\n${row(0.5)}\n`, 'f.csv', SESSION_REQUIRED), /f\.csv, line 3, column time: time 0.5 s does not increase/);
  assert.throws(() => parseCsv(`${header}\n${row(0, { head_qw: 0.9 })}\n`, 'g.csv', SESSION_REQUIRED), /g\.csv, line 2, columns head_qx\.\.head_qw: quaternion length 0\.9000/);
  assert.throws(() => parseCsv('time,head_px\n0,1\n', 'h.csv', SESSION_REQUIRED), /h\.csv, line 1: missing columns head_py/);
  assert.throws(() => parseCsv('', 'i.csv', SESSION_REQUIRED), /i\.csv: the file is empty/);
});

const chainBvh = (motion) => `HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Arm
\t{
\t\tOFFSET 0 1 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 0.5 0
\t\t}
\t}
}
MOTION
Frames: ${motion.length}
Frame Time: 0.033333
${motion.map((m) => m.join(' ')).join('\n')}
`;

test('BVH: forward kinematics of a chain turned by known angles', () => {
  const b = parseBvh(chainBvh([[1, 2, 3, 0, 0, 0, 0, 0, 0], [0, 0, 0, 90, 0, 0, 0, 0, 90], [0, 0, 0, 0, 0, 0, 0, 90, 0]]), 'chain.bvh');
  assert.equal(b.joints.length, 3);
  const P = new BvhPoser(b);
  const close = (a, e) => e.forEach((x, k) => assert.ok(Math.abs(a[k] - x) < 1e-12, `${a[k]} vs ${x}`));
  close(P.positions(0), [1, 2, 3, 1, 3, 3, 1, 3.5, 3]);
  // Root turned 90 deg about z: +y goes to -x. The arm's own 90 about y leaves its +y offset alone.
  close(P.positions(1), [0, 0, 0, -1, 0, 0, -1.5, 0, 0]);
  // The arm turned 90 deg about x: its +y offset goes to +z.
  close(P.positions(2), [0, 0, 0, 0, 1, 0, 0, 1, 0.5]);
  assert.throws(() => parseBvh(chainBvh([[0, 0, 0, 0, 0, 0, 0, 0]]), 'short.bvh'), /short\.bvh, line 19: 8 values, the hierarchy has 9 channels \(truncated\)/);
  assert.throws(() => parseBvh(chainBvh([[0, 0, 0, 0, 0, 'x', 0, 0, 0]]), 'bad.bvh'), /bad\.bvh, line 19, value 6: 'x' is not a finite number/);
  assert.throws(() => parseBvh(chainBvh([[0, 0, 0, 0, 0, 0, 0, 0, 0]]).replace('Frames: 1', 'Frames: 2'), 'cut.bvh'), /cut\.bvh, line 20: truncated: 1 of 2 frames present/);
  assert.throws(() => parseBvh('HIERARCHY\nROOT Hips\n{\n', 'x.bvh'), /no MOTION section/);
});

test('ray errors: known directions in a turned root frame', () => {
  const col = (...v) => Float64Array.from(v);
  const head = { x: col(0, 0, 0), y: col(0, 0, 0), z: col(0, 0, 0) };
  // Target straight ahead at 2 m; the fingertip 10 deg to the right, then 5 deg up, then on the line.
  const t10 = Math.tan((10 * Math.PI) / 180) * 0.5, t5 = Math.tan((5 * Math.PI) / 180) * 0.5;
  const tip = { x: col(t10, 0, 0), y: col(0, t5, 0), z: col(0.5, 0.5, 0.5) };
  const target = { x: col(0, 0, 0), y: col(0, 0, 0), z: col(2, 2, 2) };
  const e = rayErrors(head, tip, target, 0, 3);
  assert.ok(Math.abs(e.he[0] - 10) < 1e-12 && Math.abs(e.ve[0]) < 1e-12);
  assert.ok(Math.abs(e.he[1]) < 1e-12 && Math.abs(e.ve[1] - 5) < 1e-12);
  assert.ok(Math.abs(e.pe[2] - 1.5) < 1e-12);
  // The same scene turned 90 deg (facing +x) in a root of yaw 90 gives the same errors.
  const turn = (v) => ({ x: v.z, y: v.y, z: v.x.map((x) => -x) });
  const e90 = rayErrors(turn(head), turn(tip), turn(target), 90, 3);
  for (const k of ['he', 've', 'pe']) e[k].forEach((x, i) => assert.ok(Math.abs(e90[k][i] - x) < 1e-9, `${k}[${i}]`));
  assert.ok(Math.abs(headingDeg(0, Math.sin(Math.PI / 4), 0, Math.cos(Math.PI / 4)) - 90) < 1e-9);  // 90 deg about +y faces +x
});

test('acts, actions and the completion state of a constructed reach', () => {
  // Two acts of 60 frames: rest, a reach from frame 10 to 20, a hold to 40, back by 50:
  // Begin at 10 (the last frame at rest), the hold 20..40 (the fingertip still from 21), its middle 30.
  const n = 120, cols = Object.fromEntries(SESSION_REQUIRED.map((c) => [c, new Float64Array(n)]));
  for (let i = 0; i < n; ++i) {
    const k = i % 60, u = k < 10 ? 0 : k < 20 ? (k - 10) / 10 : k < 40 ? 1 : k < 50 ? 1 - (k - 40) / 10 : 0;
    cols.time[i] = i / 30;
    cols.head_qw[i] = cols.hand_qw[i] = 1;
    cols.head_py[i] = 1.6;
    cols.tip_py[i] = 0.8 + 0.6 * u;
    cols.tip_pz[i] = 0.1 + 0.4 * u;
    cols.user_target_z[i] = i < 60 ? 2 : 0.5;   // far: pointing; then within 0.8 m: touching
    cols.user_target_y[i] = i < 60 ? 1.6 : 1.4;
  }
  const { acts } = deicticActs({ rows: n, columns: cols, text: {} }, [0, 1.6, 0]);
  assert.equal(acts.length, 2);
  assert.deepEqual(acts.map((a) => a.action), ['pointing', 'touching']);
  assert.deepEqual(acts.map((a) => [a.begin, a.cs, a.endState]), [[10, 30, 41], [70, 90, 101]]);
  // An explicit completion_state column wins.
  cols.completion_state = new Float64Array(n);
  cols.completion_state[33] = 1;
  assert.equal(deicticActs({ rows: n, columns: cols, text: {} }, [0, 1.6, 0]).acts[0].cs, 33);
});

test('rooms: deixis-room version 1, errors naming the field; datasets refuse mismatched files', () => {
  const room = parseRoom(JSON.stringify({ format: 'deixis-room', version: 1, placement: { position: [0, 1.6, 0], yaw_deg: 30 },
    objects: [{ id: 'tv', label: 'tv', position: [1, 1, 2], box: { size: [1, 0.6, 0.1], yaw_deg: 180 } }] }), 'r.json');
  assert.equal(room.placement.yawDeg, 30);
  assert.deepEqual(room.objects[0].halfExtents, [0.5, 0.3, 0.05]);
  assert.ok(Math.abs(room.objects[0].rotation[1] - 1) < 1e-12);
  assert.throws(() => parseRoom('{"format":"deixis-room","version":2}', 'v.json'), /v\.json, version: 2 is not supported/);
  assert.throws(() => parseRoom('{"format":"deixis-room","version":1,"placement":{"position":[0,0,0]},"objects":[{"position":[0,0],"box":{}}]}', 'p.json'),
    /p\.json, objects\[0\]\.position: must be an array of 3 finite numbers/);
  assert.throws(() => parseRoom('{oops', 'j.json'), /j\.json: not valid JSON/);
  const s = parseCsv(`${header}\n${row(0)}\n${row(1)}\n`, 's.csv', SESSION_REQUIRED);
  const oneFrame = parseCsv(`${header}\n${row(0)}\n`, 's1.csv', SESSION_REQUIRED);
  assert.throws(() => buildDataset({ session: s, output: { ...oneFrame, rows: 1 }, names: { session: 's.csv', output: 'o.csv' } }), /o\.csv: has 1 frames, the session s\.csv has 2/);
  const d = buildDataset({ session: s, avatarRoom: room, names: {} });
  assert.equal(d.avatarYawDeg, 30);  // the room's placement sets the avatar's root yaw
});

test('inferred targets: the output names objects of the rooms; the viewer places them', () => {
  const tracking = SESSION_TRACKING.join(',');
  const trow = (t) => SESSION_TRACKING.map((c) => (c === 'time' ? t : c.endsWith('_qw') ? 1 : c.includes('_q') ? 0 : 0.5)).join(',');
  const s = parseCsv(`${tracking}\n${trow(0)}\n${trow(1)}\n${trow(2)}\n`, 'tracking.csv', SESSION_REQUIRED);
  assert.equal(s.columns.user_target_x, undefined);  // tracking alone is a session
  assert.equal(csvKind(`${tracking}\n`), 'session');
  const outCols = OUTPUT_REQUIRED;
  const orow = (t, u, a, act) => `${outCols.map((c) => (c === 'time' ? t : c.endsWith('_qw') ? 1 : c.includes('_q') ? 0 : 0.25)).join(',')},${u},${a},${act},0.9`;
  const header = `${outCols.join(',')},target_user_id,target_avatar_id,target_action,target_confidence`;
  const o = parseCsv(`${header}\n${orow(0, '', '', '')}\n${orow(1, 'lamp', 'floor-lamp', 'pointing')}\n${orow(2, 'lamp', 'floor-lamp', 'pointing')}\n`, 'out.csv', OUTPUT_REQUIRED);
  const room = (id, p) => parseRoom(JSON.stringify({ format: 'deixis-room', version: 1, placement: { position: [0, 0, 0] },
    objects: [{ id, label: id, position: p, box: { size: [0.3, 0.3, 0.3] } }] }), `${id}.json`);
  const d = buildDataset({ session: s, output: o, userRoom: room('lamp', [1, 2, 3]), avatarRoom: room('floor-lamp', [-1, 0.5, 2]), names: { output: 'out.csv' } });
  const c = d.session.columns;
  assert.ok(Number.isNaN(c.user_target_x[0]) && Number.isNaN(c.avatar_target_z[0]));
  assert.deepEqual([c.user_target_x[1], c.user_target_y[1], c.user_target_z[1]], [1, 2, 3]);
  assert.deepEqual([c.avatar_target_x[2], c.avatar_target_y[2], c.avatar_target_z[2]], [-1, 0.5, 2]);
  assert.ok(Number.isNaN(d.avatar.he[0]) && Number.isFinite(d.avatar.he[1]));
  assert.deepEqual(d.acts.map((a) => [a.start, a.end, a.action]), [[0, 1, 'none'], [1, 3, 'pointing']]);
  assert.throws(() => buildDataset({ session: s, output: o, userRoom: room('cup', [0, 0, 0]), avatarRoom: room('floor-lamp', [0, 0, 0]), names: { output: 'out.csv' } }),
    /out\.csv, line 3, column target_user_id: object 'lamp' is not in the user's room/);
});
