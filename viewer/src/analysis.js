// What the viewer measures and marks, per frame:
// - the eye-fingertip ray errors of the paper (section 5.1.1): the horizontal
//   error HE and vertical error VE between the ray head->fingertip and the line
//   head->target, both in the person's root frame, HE from the projections on
//   the horizontal plane (atan2(x, z)), VE from the projections on the sagittal
//   plane (atan2(y, z)), degrees, signed (positive: the ray passes right of /
//   above the target); and the fingertip-to-target distance PE, metres;
// - the deictic acts (runs of frames with one target pair), each act's action
//   (touching when the user's target is within 0.8 m x scale of the user's
//   root, as `deixis retarget --mode auto`, or as the output CSV's
//   target_action says when the targets were inferred), and its states Gaze, Begin,
//   completion state (CS) and End, from the user's motion unless the session
//   carries them (a `state` column, or `completion_state` 0/1).

const DEG = 180 / Math.PI;

/// Yaw (degrees, about +y, 0 facing +z, 90 facing +x) of a head quaternion's forward axis.
export function headingDeg(qx, qy, qz, qw) {
  // Third column of the rotation matrix: the head's +z in the room.
  const fx = 2 * (qx * qz + qw * qy);
  const fz = 1 - 2 * (qx * qx + qy * qy);
  return Math.atan2(fx, fz) * DEG;
}

function wrapDeg(a) {
  let x = a % 360;
  if (x > 180) x -= 360;
  if (x <= -180) x += 360;
  return x;
}

/// HE, VE (degrees) and PE (metres) for every frame, as Float64Arrays.
/// `head`, `tip`, `target`: {x, y, z} of Float64Array columns; `yawDeg`: the root's yaw.
export function rayErrors(head, tip, target, yawDeg, rows) {
  const he = new Float64Array(rows), ve = new Float64Array(rows), pe = new Float64Array(rows);
  const a = yawDeg / DEG;
  const rx = Math.cos(a), rz = -Math.sin(a);   // the root's right axis in the room
  const fx = Math.sin(a), fz = Math.cos(a);    // and its forward axis
  for (let i = 0; i < rows; ++i) {
    const ex = tip.x[i] - head.x[i], ey = tip.y[i] - head.y[i], ez = tip.z[i] - head.z[i];
    const wx = target.x[i] - head.x[i], wy = target.y[i] - head.y[i], wz = target.z[i] - head.z[i];
    const rayX = ex * rx + ez * rz, rayZ = ex * fx + ez * fz;
    const wantX = wx * rx + wz * rz, wantZ = wx * fx + wz * fz;
    he[i] = wrapDeg((Math.atan2(rayX, rayZ) - Math.atan2(wantX, wantZ)) * DEG);
    ve[i] = wrapDeg((Math.atan2(ey, rayZ) - Math.atan2(wy, wantZ)) * DEG);
    pe[i] = Math.hypot(tip.x[i] - target.x[i], tip.y[i] - target.y[i], tip.z[i] - target.z[i]);
  }
  return { he, ve, pe };
}

const STATE_NAMES = ['Idle', 'Gaze', 'Begin', 'Hold', 'End'];

/// The acts of a session: [{start, end (exclusive), action, gaze, begin, cs, endState}]
/// (frame indices; -1 where not found) and `stateOf`: Uint8Array of STATE_NAMES indices.
export function deicticActs(s, rootOrigin, scale = 1) {
  const c = s.columns, n = s.rows;
  const acts = [];
  let start = 0;
  // NaN (no target on that frame) equals NaN here: a run without a target is one act too.
  const same = (i, j) => ['user_target_x', 'user_target_y', 'user_target_z', 'avatar_target_x', 'avatar_target_y', 'avatar_target_z']
    .every((k) => Object.is(c[k][i], c[k][j]));
  for (let i = 1; i <= n; ++i) {
    if (i === n || !same(i, start)) { acts.push({ start, end: i }); start = i; }
  }
  const dt = n > 1 ? (c.time[n - 1] - c.time[0]) / (n - 1) : 1 / 30;
  const tipSpeed = new Float64Array(n);   // m/s, backward difference
  const headTurn = new Float64Array(n);   // deg/s, from the heading and the pitch
  for (let i = 1; i < n; ++i) {
    const d = Math.hypot(c.tip_px[i] - c.tip_px[i - 1], c.tip_py[i] - c.tip_py[i - 1], c.tip_pz[i] - c.tip_pz[i - 1]);
    tipSpeed[i] = d / (c.time[i] - c.time[i - 1]);
    const dq = Math.abs(c.head_qx[i] * c.head_qx[i - 1] + c.head_qy[i] * c.head_qy[i - 1] +
      c.head_qz[i] * c.head_qz[i - 1] + c.head_qw[i] * c.head_qw[i - 1]);
    headTurn[i] = 2 * Math.acos(Math.min(1, dq)) * DEG / (c.time[i] - c.time[i - 1]);
  }
  tipSpeed[0] = tipSpeed[1] || 0;
  headTurn[0] = headTurn[1] || 0;
  const moving = 0.05;   // m/s: the fingertip is still below this
  const turning = 5;     // deg/s: the head is still below this
  const stateOf = new Uint8Array(n);
  const explicitCs = c.completion_state;
  const explicitState = s.text && s.text.state;
  for (const act of acts) {
    const i0 = act.start;
    const tx = c.user_target_x[i0] - rootOrigin[0], ty = c.user_target_y[i0] - rootOrigin[1], tz = c.user_target_z[i0] - rootOrigin[2];
    const given = s.text && s.text.target_action && s.text.target_action[i0];
    act.action = given === 'touching' || given === 'pointing' ? given
      : Number.isNaN(tx) ? 'none' : Math.hypot(tx, ty, tz) < 0.8 * scale ? 'touching' : 'pointing';
    act.gaze = act.begin = act.cs = act.endState = -1;
    if (explicitState) {
      for (let i = act.start; i < act.end; ++i) {
        const k = STATE_NAMES.findIndex((nm) => nm.toLowerCase() === String(explicitState[i]).toLowerCase());
        stateOf[i] = k < 0 ? 0 : k;
        if (k === 1 && act.gaze < 0) act.gaze = i;
        if (k === 2 && act.begin < 0) act.begin = i;
        if (k === 4 && act.endState < 0) act.endState = i;
        if (/^(cs|completion)/i.test(String(explicitState[i])) && act.cs < 0) act.cs = i;
      }
    } else {
      for (let i = act.start; i < act.end; ++i) if (headTurn[i] > turning) { act.gaze = i - 1 < act.start ? act.start : i - 1; break; }
      for (let i = act.start; i < act.end; ++i) if (tipSpeed[i] > moving) { act.begin = i - 1 < act.start ? act.start : i - 1; break; }
      if (act.begin >= 0) {
        // The hold: the longest run of a still fingertip after the reach began.
        let best = [-1, -1], runStart = -1;
        for (let i = act.begin + 1; i <= act.end; ++i) {
          const still = i < act.end && tipSpeed[i] <= moving;
          if (still && runStart < 0) runStart = i;
          if (!still && runStart >= 0) {
            if (i - runStart > best[1] - best[0]) best = [runStart, i];
            runStart = -1;
          }
        }
        if (best[0] >= 0 && best[1] < act.end) {
          // The CS is the middle of the hold; End begins when the hand leaves it.
          act.cs = (best[0] + best[1] - 1) >> 1;
          act.holdStart = best[0];
          act.endState = best[1];
        }
      }
      for (let i = act.start; i < act.end; ++i) {
        let k = 0;
        if (act.gaze >= 0 && i >= act.gaze) k = 1;
        if (act.begin >= 0 && i >= act.begin) k = 2;
        if (act.holdStart >= 0 && i >= act.holdStart) k = 3;
        if (act.endState >= 0 && i >= act.endState) k = 4;
        if (k === 4 && tipSpeed[i] <= moving && i > act.endState + 1) k = 0;  // back at rest
        stateOf[i] = k;
      }
    }
    if (explicitCs) {
      act.cs = -1;
      for (let i = act.start; i < act.end; ++i) if (explicitCs[i] > 0.5) { act.cs = i; break; }
    }
  }
  return { acts, stateOf, stateNames: STATE_NAMES, dt };
}
