// One loaded session, whatever came in: the session CSV (the user and both
// targets), the retarget output CSV (the avatar's effectors), the BVH (the
// avatar's solved upper body) and the two rooms. Cross-file checks (frame
// counts, the BVH's axes) are made here; everything the page draws or shows
// per frame is read from this object.
import { InputError } from './errors.js';
import { BvhPoser } from './bvh.js';
import { deicticActs, headingDeg, rayErrors } from './analysis.js';

// Eye height of a 1.70 m person (the root origin is at the head): the floor is drawn this far below it.
const EYE_HEIGHT_M = 1.6;

const xyzOf = (c, p) => ({ x: c[`${p}_px`] || c[`${p}_x`], y: c[`${p}_py`] || c[`${p}_y`], z: c[`${p}_pz`] || c[`${p}_z`] });

/// parts: { session, output, bvh, userRoom, avatarRoom, names: {session, output, bvh}, avatarYawDeg, userYawDeg }
export function buildDataset(parts) {
  let { session } = parts;
  const { output, bvh } = parts;
  if (!session && !output) throw new InputError('(nothing loaded)', '', 'needs a session CSV or a retarget output CSV');
  const names = parts.names || {};
  if (session && output && session.rows !== output.rows) {
    throw new InputError(names.output || 'output CSV', '',
      `has ${output.rows} frames, the session ${names.session || ''} has ${session.rows}: not the same session`);
  }
  const rows = (session || output).rows;
  const time = (session || output).columns.time;
  const d = { rows, time, session, output, bvh: null, names, userRoom: parts.userRoom || null, avatarRoom: parts.avatarRoom || null };
  d.fps = rows > 1 ? (rows - 1) / (time[rows - 1] - time[0]) : 30;
  if (bvh) {
    if (bvh.frames !== rows) {
      throw new InputError(names.bvh || 'BVH', 'Frames', `${bvh.frames} frames, the CSV has ${rows}: not the same session`);
    }
    d.bvh = bvh;
    d.poser = new BvhPoser(bvh);
    d.parents = bvh.joints.map((j) => j.parent);
    // The BVH's axes: the CSV's (the default of --bvh-axes) or right-handed (z negated):
    // whichever puts a joint on the output's solved head.
    d.bvhZSign = 1;
    if (output) {
      const pos = d.poser.positions(0), c = output.columns;
      let best = [Infinity, 1];
      for (const sign of [1, -1]) {
        for (let j = 0; j < bvh.joints.length; ++j) {
          const e = Math.hypot(pos[3 * j] - c.ik_head_px[0], pos[3 * j + 1] - c.ik_head_py[0], sign * pos[3 * j + 2] - c.ik_head_pz[0]);
          if (e < best[0]) best = [e, sign];
        }
      }
      d.bvhZSign = best[1];
    }
  }
  if (session && !session.columns.user_target_x) {
    // Targets inferred by deixis retarget: the output names an object of each room per frame.
    session = withRoomTargets(session, output, d.userRoom, d.avatarRoom, names);
    d.session = session;
  }
  if (session) {
    const c = session.columns;
    d.userRootOrigin = [c.head_px[0], c.head_py[0], c.head_pz[0]];
    d.userYawDeg = parts.userYawDeg ?? (d.userRoom ? d.userRoom.placement.yawDeg : headingDeg(c.head_qx[0], c.head_qy[0], c.head_qz[0], c.head_qw[0]));
    d.user = rayErrors(xyzOf(c, 'head'), xyzOf(c, 'tip'), xyzOf(c, 'user_target'), d.userYawDeg, rows);
    const a = deicticActs(session, d.userRootOrigin, 1);
    d.acts = a.acts; d.stateOf = a.stateOf; d.stateNames = a.stateNames;
    d.completionFrames = d.acts.map((x) => x.cs).filter((x) => x >= 0);
    d.userFloorY = c.head_py[0] - EYE_HEIGHT_M;
  } else {
    d.acts = []; d.completionFrames = [];
  }
  d.avatarYawDeg = parts.avatarYawDeg ?? (d.avatarRoom ? d.avatarRoom.placement.yawDeg : 0);
  if (output) {
    const c = output.columns;
    d.avatarFloorY = c.head_py[0] - EYE_HEIGHT_M;
    if (session) d.avatar = rayErrors(xyzOf(c, 'head'), xyzOf(c, 'tip'), xyzOf(session.columns, 'avatar_target'), d.avatarYawDeg, rows);
  } else if (session) {
    d.avatarFloorY = d.avatarRoom ? d.avatarRoom.placement.position[1] - EYE_HEIGHT_M : d.userFloorY;
  }
  return d;
}

/// A session without target columns, given the target columns from the
/// output's target_user_id / target_avatar_id and the rooms' objects (their
/// target positions); NaN where a frame has no target or no room says where
/// it is. The inferred action comes along as the session's target_action.
function withRoomTargets(session, output, userRoom, avatarRoom, names) {
  const rows = session.rows;
  const cols = { ...session.columns };
  const text = { ...session.text };
  const ids = output && output.text;
  for (const [who, room, idColumn] of [['user', userRoom, 'target_user_id'], ['avatar', avatarRoom, 'target_avatar_id']]) {
    const x = new Float64Array(rows).fill(NaN), y = new Float64Array(rows).fill(NaN), z = new Float64Array(rows).fill(NaN);
    const column = ids && ids[idColumn];
    if (column && room) {
      const at = new Map(room.objects.map((o) => [o.id, o.position]));
      for (let i = 0; i < rows; ++i) {
        const p = at.get(column[i]);
        if (!p && column[i]) {
          throw new InputError(names.output || 'output CSV', `line ${i + 2}, column ${idColumn}`,
            `object '${column[i]}' is not in the ${who}'s room (${room.name || 'its room file'})`);
        }
        if (p) { x[i] = p[0]; y[i] = p[1]; z[i] = p[2]; }
      }
    }
    cols[`${who}_target_x`] = x; cols[`${who}_target_y`] = y; cols[`${who}_target_z`] = z;
  }
  if (ids && ids.target_action) text.target_action = ids.target_action;
  return { ...session, columns: cols, text };
}

/// The act containing frame i, or null.
export function actAt(d, i) {
  for (const a of d.acts) if (i >= a.start && i < a.end) return a;
  return null;
}
