// Room descriptions, format "deixis-room" version 1 (scene/README.md,
// scene/room_json.hpp): a name, the person's placement (root position and
// yaw) and objects with id, label, target position, an oriented box (size,
// optional centre, rotation x y z w or yaw_deg), optional normal and the
// pointable/touchable flags. Read for drawing; the C++ reader is the strict one,
// but what the viewer needs is checked here with messages naming the field.
import { InputError } from './errors.js';

function vec(v, n, where, file) {
  if (!Array.isArray(v) || v.length !== n || !v.every((x) => typeof x === 'number' && Number.isFinite(x))) {
    throw new InputError(file, where, `must be an array of ${n} finite numbers`);
  }
  return v;
}

/// { name, placement: {position, yawDeg}, objects: [{id, label, position, center, halfExtents, rotation, touchable, pointable}] }
export function parseRoom(text, file) {
  let doc;
  try { doc = JSON.parse(text); } catch (e) { throw new InputError(file, '', `not valid JSON: ${e.message}`); }
  if (!doc || typeof doc !== 'object' || Array.isArray(doc)) throw new InputError(file, '', 'the document must be a JSON object');
  if (doc.format !== 'deixis-room') throw new InputError(file, 'format', `is '${doc.format}', expected 'deixis-room'`);
  if (doc.version !== 1) throw new InputError(file, 'version', `${doc.version} is not supported (this viewer reads version 1)`);
  if (!doc.placement || typeof doc.placement !== 'object') throw new InputError(file, 'placement', 'missing');
  const placement = { position: vec(doc.placement.position, 3, 'placement.position', file), yawDeg: doc.placement.yaw_deg || 0 };
  if (!Array.isArray(doc.objects)) throw new InputError(file, 'objects', 'must be an array');
  const objects = doc.objects.map((o, i) => {
    const at = `objects[${i}]`;
    if (!o || typeof o !== 'object') throw new InputError(file, at, 'must be an object');
    const position = vec(o.position, 3, `${at}.position`, file);
    if (!o.box || typeof o.box !== 'object') throw new InputError(file, `${at}.box`, 'missing');
    const size = vec(o.box.size, 3, `${at}.box.size`, file);
    if (!size.every((s) => s > 0)) throw new InputError(file, `${at}.box.size`, 'each edge must be positive (metres)');
    const center = o.box.center !== undefined ? vec(o.box.center, 3, `${at}.box.center`, file) : position;
    let rotation = null;
    if (o.box.rotation !== undefined) rotation = vec(o.box.rotation, 4, `${at}.box.rotation`, file);
    else if (typeof o.box.yaw_deg === 'number') {
      const h = (o.box.yaw_deg * Math.PI) / 360;
      rotation = [0, Math.sin(h), 0, Math.cos(h)];
    }
    return {
      id: String(o.id ?? i), label: String(o.label ?? o.id ?? ''), position, center,
      halfExtents: size.map((s) => s / 2), rotation, touchable: !!o.touchable, pointable: o.pointable !== false,
    };
  });
  return { name: String(doc.name || ''), placement, objects };
}
