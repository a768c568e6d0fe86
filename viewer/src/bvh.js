// BVH reader and forward kinematics for the skeleton `deixis retarget --bvh`
// writes (ik/bvh_writer.hpp): any channel order, degrees, metres. A joint's
// local rotation is the product of its rotation channels in the order listed;
// world = parent world * (offset, local rotation). End Sites are joints too
// (the head top, the index fingertip) so they can be drawn and checked.
import { InputError } from './errors.js';
import { plainDecimal } from './numbers.js';

const DEG = Math.PI / 180;

/// { joints: [{name, parent, offset:[x,y,z], channels:[...], channelStart}],
///   frames, frameTime, motion: Float64Array(frames * channelCount), channelCount }
export function parseBvh(text, file) {
  if (typeof text !== 'string' || text.length === 0) throw new InputError(file, '', 'the file is empty');
  const lines = text.split('\n');
  let li = 0;
  const tokens = [];  // [token, line number] for the hierarchy part
  for (; li < lines.length; ++li) {
    const t = lines[li].trim();
    if (t === 'MOTION') break;
    for (const w of t.split(/\s+/)) if (w) tokens.push([w, li + 1]);
  }
  if (li >= lines.length) throw new InputError(file, '', "no MOTION section: not a BVH file, or truncated");
  let ti = 0;
  const next = (what) => {
    if (ti >= tokens.length) throw new InputError(file, `line ${li + 1}`, `hierarchy ends early: expected ${what}`);
    return tokens[ti++];
  };
  const expect = (want) => {
    const [w, n] = next(want);
    if (w !== want) throw new InputError(file, `line ${n}`, `expected '${want}', found '${w.slice(0, 30)}'`);
  };
  const number = (what) => {
    const [w, n] = next(what);
    const v = Number(w);
    if (!Number.isFinite(v)) throw new InputError(file, `line ${n}`, `${what}: '${w.slice(0, 30)}' is not a finite number`);
    return v;
  };
  expect('HIERARCHY');
  const joints = [];
  let channelCount = 0;
  const readJoint = (parent, isEnd, name) => {
    const index = joints.length;
    const j = { name, parent, offset: [0, 0, 0], channels: [], channelStart: channelCount, end: isEnd };
    joints.push(j);
    expect('{');
    expect('OFFSET');
    j.offset = [number('OFFSET x'), number('OFFSET y'), number('OFFSET z')];
    if (!isEnd) {
      expect('CHANNELS');
      const [cw, cn] = next('a channel count');
      const count = Number(cw);
      if (!Number.isInteger(count) || count < 0 || count > 6) throw new InputError(file, `line ${cn}`, `bad channel count '${cw}'`);
      for (let k = 0; k < count; ++k) {
        const [c, n] = next('a channel name');
        if (!/^[XYZ](position|rotation)$/.test(c)) throw new InputError(file, `line ${n}`, `unknown channel '${c.slice(0, 30)}'`);
        j.channels.push(c);
      }
      channelCount += count;
    }
    for (;;) {
      const [w, n] = next("'}'");
      if (w === '}') break;
      if (w === 'JOINT') readJoint(index, false, next('a joint name')[0]);
      else if (w === 'End') { expect('Site'); readJoint(index, true, `${name} end`); }
      else throw new InputError(file, `line ${n}`, `expected JOINT, End Site or '}', found '${w.slice(0, 30)}'`);
    }
  };
  expect('ROOT');
  readJoint(-1, false, next('the root name')[0]);
  if (ti !== tokens.length) throw new InputError(file, `line ${tokens[ti][1]}`, 'text after the root joint');
  // MOTION
  const framesLine = (lines[li + 1] || '').trim().match(/^Frames:\s*(\d+)$/);
  if (!framesLine) throw new InputError(file, `line ${li + 2}`, "expected 'Frames: N'");
  const frames = Number(framesLine[1]);
  const timeLine = (lines[li + 2] || '').trim().match(/^Frame Time:\s*(\S+)$/);
  const frameTime = timeLine ? Number(timeLine[1]) : NaN;
  if (!(frameTime > 0)) throw new InputError(file, `line ${li + 3}`, "expected 'Frame Time: seconds' (a positive number)");
  const motion = new Float64Array(frames * channelCount);
  for (let f = 0; f < frames; ++f) {
    const n = li + 4 + f;
    const line = lines[n - 1];
    if (line === undefined || line.trim() === '') {
      throw new InputError(file, `line ${n}`, `truncated: ${f} of ${frames} frames present`);
    }
    // Values separated by single spaces (the writer's form) are read in place; anything else is split.
    let k = 0, at = 0;
    const end = line.length - (line.endsWith('\r') ? 1 : 0);
    for (; k < channelCount && at <= end; ++k) {
      let next = line.indexOf(' ', at);
      if (next < 0 || next > end) next = end;
      const v = plainDecimal(line, at, next);
      if (v === undefined) break;
      motion[f * channelCount + k] = v;
      at = next + 1;
    }
    if (k === channelCount && at > end) continue;
    const vals = line.trim().split(/\s+/);
    if (vals.length !== channelCount) {
      throw new InputError(file, `line ${n}`, `${vals.length} values, the hierarchy has ${channelCount} channels${vals.length < channelCount ? ' (truncated)' : ''}`);
    }
    for (let j = 0; j < channelCount; ++j) {
      const v = Number(vals[j]);
      if (!Number.isFinite(v)) throw new InputError(file, `line ${n}, value ${j + 1}`, `'${vals[j].slice(0, 30)}' is not a finite number`);
      motion[f * channelCount + j] = v;
    }
  }
  return { joints, frames, frameTime, motion, channelCount };
}

// 3x3 row-major helpers on plain arrays, to stay allocation-free per frame.
function mul3(a, b, out) {
  for (let r = 0; r < 3; ++r) {
    for (let c = 0; c < 3; ++c) {
      out[r * 3 + c] = a[r * 3] * b[c] + a[r * 3 + 1] * b[3 + c] + a[r * 3 + 2] * b[6 + c];
    }
  }
}
function axisRotation(axis, deg, out) {
  const c = Math.cos(deg * DEG), s = Math.sin(deg * DEG);
  out.fill(0);
  if (axis === 'X') { out[0] = 1; out[4] = c; out[5] = -s; out[7] = s; out[8] = c; }
  else if (axis === 'Y') { out[4] = 1; out[0] = c; out[2] = s; out[6] = -s; out[8] = c; }
  else { out[8] = 1; out[0] = c; out[1] = -s; out[3] = s; out[4] = c; }
}

/// Forward kinematics, reusing its buffers: positions(f) returns a
/// Float64Array(3 * joints) of world positions (the BVH's coordinates).
export class BvhPoser {
  constructor(bvh) {
    this.bvh = bvh;
    const n = bvh.joints.length;
    this.rot = new Float64Array(9 * n);
    this.pos = new Float64Array(3 * n);
    this.local = new Float64Array(9);
    this.axis = new Float64Array(9);
    this.tmp = new Float64Array(9);
  }
  positions(frame) {
    const { joints, motion, channelCount } = this.bvh;
    const f = Math.max(0, Math.min(this.bvh.frames - 1, frame | 0));
    const base = f * channelCount;
    const { rot, pos, local, axis, tmp } = this;
    for (let j = 0; j < joints.length; ++j) {
      const J = joints[j];
      local.fill(0); local[0] = local[4] = local[8] = 1;
      let tx = J.offset[0], ty = J.offset[1], tz = J.offset[2];
      for (let k = 0; k < J.channels.length; ++k) {
        const ch = J.channels[k];
        const v = motion[base + J.channelStart + k];
        if (ch[1] === 'p') {  // Xposition etc. replace the offset (the root's place in the room)
          if (ch[0] === 'X') tx = v; else if (ch[0] === 'Y') ty = v; else tz = v;
        } else {
          axisRotation(ch[0], v, axis);
          mul3(local, axis, tmp);
          local.set(tmp);
        }
      }
      if (J.parent < 0) {
        rot.set(local, 9 * j);
        pos[3 * j] = tx; pos[3 * j + 1] = ty; pos[3 * j + 2] = tz;
      } else {
        const p = J.parent;
        const R = rot.subarray(9 * p, 9 * p + 9);
        pos[3 * j] = pos[3 * p] + R[0] * tx + R[1] * ty + R[2] * tz;
        pos[3 * j + 1] = pos[3 * p + 1] + R[3] * tx + R[4] * ty + R[5] * tz;
        pos[3 * j + 2] = pos[3 * p + 2] + R[6] * tx + R[7] * ty + R[8] * tz;
        mul3(R, local, tmp);
        rot.set(tmp, 9 * j);
      }
    }
    return pos;
  }
}
