// The model's convention (left-handed: x right, y up, z forward; metres;
// quaternions x y z w) to three.js's (right-handed, z towards the viewer):
// a reflection of z, so a point (x, y, z) -> (x, y, -z) and a rotation
// q = (x, y, z, w) -> (-x, -y, z, w) (the rotation conjugated by the reflection).
export function setPoint(v, x, y, z) { v.set(x, y, -z); return v; }
export function setRotation(q, x, y, z, w) { q.set(-x, -y, z, w); return q; }
