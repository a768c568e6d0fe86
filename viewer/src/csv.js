// The two CSV files deixis writes (README.md, "deixis retarget"): the session
// (the user's tracking and both targets) and the retarget output (the avatar's
// effectors, the network's y0..y20, the solved skeleton's fingertip and head).
// Columns are found by name in any order; unknown ones are ignored. Numbers are
// parsed strictly: an empty field, a non-number or a NaN is an error naming
// file, line and column, as the CLI does.
import { InputError } from './errors.js';
import { plainDecimal } from './numbers.js';

const pose7 = (p) => [`${p}_px`, `${p}_py`, `${p}_pz`, `${p}_qx`, `${p}_qy`, `${p}_qz`, `${p}_qw`];
const xyz = (p) => [`${p}_x`, `${p}_y`, `${p}_z`];
const pxyz = (p) => [`${p}_px`, `${p}_py`, `${p}_pz`];

// The session's tracking; its targets are optional as a whole (deixis retarget
// --user-room/--avatar-room infers them, and the output CSV names the objects).
export const SESSION_TRACKING = ['time', ...pose7('head'), ...pose7('hand'), ...pxyz('tip')];
export const SESSION_TARGETS = [...xyz('user_target'), ...xyz('avatar_target')];
export const SESSION_REQUIRED = [...SESSION_TRACKING, ...SESSION_TARGETS];
export const OUTPUT_REQUIRED = ['time', ...pose7('head'), ...pose7('hand'), ...pxyz('tip'),
  ...pxyz('ik_tip'), ...pxyz('ik_head')];
// Optional text columns: a session's states and action; the output's inferred
// targets (object ids in each room, the action).
const TEXT_COLUMNS = ['state', 'action', 'target_user_id', 'target_avatar_id', 'target_action'];
const OPTIONAL_NUMERIC = ['frame', 'completion_state', 'target_confidence'];

function splitLines(text) {
  const lines = text.split('\n');
  for (let i = 0; i < lines.length; ++i) if (lines[i].endsWith('\r')) lines[i] = lines[i].slice(0, -1);
  while (lines.length && lines[lines.length - 1] === '') lines.pop();
  return lines;
}

/// The header's kind: 'output' (has ik_tip_px), 'session' (has user_target_x) or null.
export function csvKind(text) {
  const nl = text.indexOf('\n');
  const header = (nl < 0 ? text : text.slice(0, nl)).split(',').map((s) => s.trim());
  if (header.includes('ik_tip_px')) return 'output';
  if (header.includes('user_target_x') || header.includes('head_px')) return 'session';
  return null;
}

/// Parses `text` as a CSV with the `required` columns. Returns
/// { rows, columns: {name: Float64Array}, text: {name: string[]} }.
export function parseCsv(text, file, required) {
  if (typeof text !== 'string' || text.length === 0) throw new InputError(file, '', 'the file is empty');
  if (text.indexOf('\0') >= 0) throw new InputError(file, '', 'contains NUL bytes: not a text CSV file');
  const lines = splitLines(text);
  if (lines.length === 0) throw new InputError(file, '', 'the file is empty');
  const header = lines[0].split(',').map((s) => s.trim());
  const index = new Map();
  header.forEach((name, k) => { if (!index.has(name)) index.set(name, k); });
  // A session without any target column is tracking alone; with some of them, all six are needed.
  if (required === SESSION_REQUIRED && !SESSION_TARGETS.some((n) => index.has(n))) required = SESSION_TRACKING;
  const missing = required.filter((n) => !index.has(n));
  if (missing.length) {
    throw new InputError(file, 'line 1', `missing column${missing.length > 1 ? 's' : ''} ${missing.join(', ')}`);
  }
  const rows = lines.length - 1;
  if (rows === 0) throw new InputError(file, 'line 2', 'no data rows after the header');
  const numeric = [...required, ...OPTIONAL_NUMERIC.filter((n) => index.has(n) && !required.includes(n))];
  const cols = numeric.map((n) => index.get(n));
  const out = numeric.map(() => new Float64Array(rows));
  const textNames = TEXT_COLUMNS.filter((n) => index.has(n));
  const textCols = textNames.map((n) => index.get(n));
  const textOut = textNames.map(() => new Array(rows));
  const width = header.length;
  // Field starts of one line, reused: only the wanted fields become strings.
  const starts = new Int32Array(width + 1);
  const wanted = cols.map((c, k) => [c, k]).sort((x, y) => x[0] - y[0]);
  for (let r = 0; r < rows; ++r) {
    const line = lines[r + 1];
    const lineNo = r + 2;
    let count = 1;
    starts[0] = 0;
    for (let at = line.indexOf(','); at >= 0; at = line.indexOf(',', at + 1)) {
      if (count < width) starts[count] = at + 1;
      ++count;
    }
    if (count !== width) {
      const what = count < width ? 'truncated' : 'too long';
      throw new InputError(file, `line ${lineNo}`,
        `${what}: ${count} field${count === 1 ? '' : 's'}, the header has ${width}`);
    }
    starts[width] = line.length + 1;
    for (let w = 0; w < wanted.length; ++w) {
      const c = wanted[w][0], k = wanted[w][1];
      let v = plainDecimal(line, starts[c], starts[c + 1] - 1);
      if (v !== undefined) { out[k][r] = v; continue; }
      const s = line.substring(starts[c], starts[c + 1] - 1);
      v = Number(s);
      // Number('') and Number('  ') are 0: an empty field is refused by name.
      if (!Number.isFinite(v) || s.trim() === '') {
        throw new InputError(file, `line ${lineNo}, column ${c + 1} (${numeric[k]})`,
          s.trim() === '' ? 'empty field' : `'${s.slice(0, 40)}' is not a finite number`);
      }
      out[k][r] = v;
    }
    for (let k = 0; k < textCols.length; ++k) textOut[k][r] = line.substring(starts[textCols[k]], starts[textCols[k] + 1] - 1).trim();
  }
  const columns = {};
  numeric.forEach((n, k) => { columns[n] = out[k]; });
  const texts = {};
  textNames.forEach((n, k) => { texts[n] = textOut[k]; });
  checkTimeAndQuaternions(columns, file, rows);
  return { rows, columns, text: texts };
}

function checkTimeAndQuaternions(c, file, rows) {
  for (let r = 1; r < rows; ++r) {
    if (!(c.time[r] > c.time[r - 1])) {
      throw new InputError(file, `line ${r + 2}, column time`, `time ${c.time[r]} s does not increase (previous ${c.time[r - 1]} s)`);
    }
  }
  for (const p of ['head', 'hand']) {
    const qx = c[`${p}_qx`], qy = c[`${p}_qy`], qz = c[`${p}_qz`], qw = c[`${p}_qw`];
    for (let r = 0; r < rows; ++r) {
      const n = Math.hypot(qx[r], qy[r], qz[r], qw[r]);
      if (Math.abs(n - 1) > 0.01) {
        throw new InputError(file, `line ${r + 2}, columns ${p}_qx..${p}_qw`, `quaternion length ${n.toFixed(4)}, more than 1% off unit length`);
      }
    }
  }
}
