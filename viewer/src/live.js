// A live stream over WebSocket: JSON text messages, one per frame (message
// shapes in viewer/README.md, "Live stream": the viewer's own "frame"
// messages with the user and the avatar, or deixisd's "avatar" messages).
// Frames are gathered into the same columns the CSV readers produce, and
// handed on a few times a second.
import { SESSION_REQUIRED, OUTPUT_REQUIRED } from './csv.js';
import { parseRoom } from './room.js';

const POSE_KEYS = ['px', 'py', 'pz', 'qx', 'qy', 'qz', 'qw'];

function finite(v, n) { return Array.isArray(v) && v.length === n && v.every((x) => typeof x === 'number' && Number.isFinite(x)); }

export class LiveStream {
  constructor(url, { onData, onError }) {
    this.url = url; this.onData = onData; this.onError = onError;
    this.session = Object.fromEntries(SESSION_REQUIRED.map((k) => [k, []]));
    this.output = Object.fromEntries(OUTPUT_REQUIRED.map((k) => [k, []]));
    this.hasAvatar = false;
    this.rooms = {};
    this.count = 0;
    this.dirty = false;
    this.ws = new WebSocket(url);
    this.ws.onmessage = (ev) => this.receive(ev.data);
    this.ws.onerror = () => onError(`live stream ${url}: connection failed or was lost`);
    this.ws.onclose = (ev) => { this.flush(); if (ev.code !== 1000 && ev.code !== 1005) onError(`live stream ${url}: closed (code ${ev.code})`); };
    this.timer = setInterval(() => this.flush(), 250);
  }

  receive(text) {
    let m;
    try { m = JSON.parse(text); } catch (e) { this.onError(`live stream, message ${this.count + 1}: not JSON (${e.message})`); return; }
    this.count += 1;
    if (m.type === 'room') {
      try { this.rooms[m.side === 'user' ? 'userRoom' : 'avatarRoom'] = parseRoom(JSON.stringify(m.room), `live room (${m.side})`); this.dirty = true; }
      catch (e) { this.onError(`live stream, message ${this.count}: ${e.message}`); }
      return;
    }
    if (m.type === 'end') { this.flush(); clearInterval(this.timer); return; }
    if (m.type === 'avatar') { this.receiveAvatar(m); return; }
    if (m.type !== 'frame') return;  // unknown types are ignored, for later versions
    const u = m.user, a = m.avatar;
    const ok = u && u.head && finite(u.head.p, 3) && finite(u.head.q, 4) && u.hand && finite(u.hand.p, 3) && finite(u.hand.q, 4) &&
      finite(u.tip, 3) && finite(u.target, 3) && a && finite(a.target, 3) && typeof m.time === 'number';
    const last = this.session.time.length ? this.session.time[this.session.time.length - 1] : -Infinity;
    if (!ok || !(m.time > last)) {
      this.onError(`live stream, message ${this.count} (frame ${m.frame}): ${ok ? 'time does not increase' : 'missing or non-finite user head/hand/tip/target or avatar target'}; skipped`);
      return;
    }
    const S = this.session;
    S.time.push(m.time);
    POSE_KEYS.forEach((k, j) => { S[`head_${k}`].push(j < 3 ? u.head.p[j] : u.head.q[j - 3]); S[`hand_${k}`].push(j < 3 ? u.hand.p[j] : u.hand.q[j - 3]); });
    ['x', 'y', 'z'].forEach((k, j) => { S[`tip_p${k}`].push(u.tip[j]); S[`user_target_${k}`].push(u.target[j]); S[`avatar_target_${k}`].push(a.target[j]); });
    const avatarOk = a.head && finite(a.head.p, 3) && finite(a.head.q, 4) && a.hand && finite(a.hand.p, 3) && finite(a.hand.q, 4) && finite(a.tip, 3);
    if (avatarOk) {
      const O = this.output;
      O.time.push(m.time);
      POSE_KEYS.forEach((k, j) => { O[`head_${k}`].push(j < 3 ? a.head.p[j] : a.head.q[j - 3]); O[`hand_${k}`].push(j < 3 ? a.hand.p[j] : a.hand.q[j - 3]); });
      ['x', 'y', 'z'].forEach((k, j) => {
        O[`tip_p${k}`].push(a.tip[j]);
        O[`ik_tip_p${k}`].push(finite(a.ik_tip, 3) ? a.ik_tip[j] : a.tip[j]);
        O[`ik_head_p${k}`].push(finite(a.ik_head, 3) ? a.ik_head[j] : a.head.p[j]);
      });
      this.hasAvatar = true;
    }
    this.dirty = true;
  }

  /// deixisd's renderer message (service/daemon/render_packet.cpp, "v": 1): one
  /// remote avatar in this room, no user and no targets. The first site seen is followed.
  receiveAvatar(m) {
    if (m.v !== 1) { this.onError(`live stream, message ${this.count}: avatar message version ${m.v}, this viewer reads 1`); return; }
    if (this.site === undefined) this.site = m.site;
    if (m.site !== this.site) return;
    const ok = m.head && finite(m.head.p, 3) && finite(m.head.q, 4) && m.hand && finite(m.hand.p, 3) && finite(m.hand.q, 4) &&
      finite(m.tip, 3) && typeof m.t === 'number' && Number.isFinite(m.t);
    const O = this.output;
    const last = O.time.length ? O.time[O.time.length - 1] : -Infinity;
    if (!ok) { this.onError(`live stream, message ${this.count} (seq ${m.seq}): missing or non-finite head/hand/tip/t; skipped`); return; }
    if (!(m.t > last)) return;  // a repeated display time (a held avatar) adds no frame
    this.avatarOnly = true;
    O.time.push(m.t);
    POSE_KEYS.forEach((k, j) => { O[`head_${k}`].push(j < 3 ? m.head.p[j] : m.head.q[j - 3]); O[`hand_${k}`].push(j < 3 ? m.hand.p[j] : m.hand.q[j - 3]); });
    ['x', 'y', 'z'].forEach((k, j) => {
      O[`tip_p${k}`].push(m.tip[j]);
      O[`ik_tip_p${k}`].push(finite(m.ik_tip, 3) ? m.ik_tip[j] : m.tip[j]);
      O[`ik_head_p${k}`].push(finite(m.ik_head, 3) ? m.ik_head[j] : m.head.p[j]);
    });
    if (m.root && finite(m.root.q, 4) && this.rootYawDeg === undefined) {
      const [x, y, z, w] = m.root.q;  // the root's forward (+z) heading
      this.rootYawDeg = (Math.atan2(2 * (x * z + w * y), 1 - 2 * (x * x + y * y)) * 180) / Math.PI;
    }
    this.dirty = true;
  }

  flush() {
    if (!this.dirty) return;
    this.dirty = false;
    const cols = (src) => Object.fromEntries(Object.entries(src).map(([k, v]) => [k, Float64Array.from(v)]));
    if (this.avatarOnly) {
      const rows = this.output.time.length;
      this.onData({ ...this.rooms, session: null, output: { rows, columns: cols(this.output), text: {} }, avatarYawDeg: this.rootYawDeg,
        names: { output: `${this.url} (deixisd, site ${this.site})` } });
      return;
    }
    const rows = this.session.time.length;
    if (!rows) { if (Object.keys(this.rooms).length) this.onData({ ...this.rooms }); return; }
    const parts = { ...this.rooms, session: { rows, columns: cols(this.session), text: {} }, names: { session: this.url, output: this.url } };
    // The avatar only when every frame had it, so both tables stay aligned.
    parts.output = this.hasAvatar && this.output.time.length === rows ? { rows, columns: cols(this.output), text: {} } : null;
    this.onData(parts);
  }

  close() { clearInterval(this.timer); this.ws.close(); }
}
