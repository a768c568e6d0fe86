// The two rooms in three.js: one renderer, one scene per room, drawn side by
// side (two viewports) or overlaid (one viewport, the avatar's camera). Every
// position handed in is in the model's convention and is converted here.
// Materials are unlit and flat, so a colour on screen is the role's colour.
import {
  BoxGeometry, Color, InstancedMesh, Object3D, ConeGeometry, CylinderGeometry, EdgesGeometry, GridHelper, Group, LineBasicMaterial,
  LineSegments, Matrix4, Mesh, MeshBasicMaterial, OctahedronGeometry, PerspectiveCamera, Quaternion, Scene, SphereGeometry,
  Vector3, WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { palette } from './palette.js';
import { setPoint, setRotation } from './convention.js';

const UP = new Vector3(0, 1, 0);
const tmpA = new Vector3(), tmpB = new Vector3(), tmpQ = new Quaternion();
const NOSE_TILT = new Quaternion().setFromAxisAngle(new Vector3(1, 0, 0), -Math.PI / 2);  // the cone's +y to the head's forward
const unitCylinder = new CylinderGeometry(1, 1, 1, 10, 1);
const unitSphere = new SphereGeometry(1, 14, 10);
const basic = (c, extra = {}) => new MeshBasicMaterial({ color: c, ...extra });

/// A rod (cylinder) from a to b (three.js coordinates), radius r.
function placeRod(mesh, a, b, r) {
  tmpA.subVectors(b, a);
  const len = tmpA.length();
  mesh.visible = len > 1e-6;
  if (!mesh.visible) return;
  mesh.position.addVectors(a, b).multiplyScalar(0.5);
  mesh.quaternion.setFromUnitVectors(UP, tmpA.divideScalar(len));
  mesh.scale.set(r, len, r);
}

/// One room: the person's markers (head, wrist, fingertip), their target and
/// ray, the avatar's skeleton (avatar room), the room's objects and a floor.
export class RoomScene {
  constructor(kind) {
    this.kind = kind;
    this.scene = new Scene();
    this.scene.background = new Color(palette.background);
    this.floor = new GridHelper(8, 16, palette.grid, palette.grid);
    this.scene.add(this.floor);
    this.markers = new Group();
    this.scene.add(this.markers);
    const wire = kind === 'avatar';  // the avatar's network effectors: outlines around the skeleton's joints
    this.head = new Mesh(unitSphere, basic(palette.head, { wireframe: wire }));
    this.head.scale.setScalar(0.09);
    this.nose = new Mesh(new ConeGeometry(0.03, 0.08, 10), basic(palette.head));
    this.wrist = new Mesh(new BoxGeometry(0.045, 0.045, 0.045), basic(palette.wrist, { wireframe: wire }));
    this.tip = new Mesh(unitSphere, basic(palette.fingertip, { wireframe: wire }));
    this.tip.scale.setScalar(0.02);
    this.hand = new Mesh(unitCylinder, basic(palette.wrist));
    this.markers.add(this.head, this.nose, this.wrist, this.tip, this.hand);
    this.target = new Mesh(new OctahedronGeometry(0.06), basic(palette.target, { wireframe: kind === 'user' }));
    this.ray = new Mesh(unitCylinder, basic(palette.ray));
    this.ray.visible = this.target.visible = this.markers.visible = false;  // until a person is placed
    this.scene.add(this.target, this.ray);
    this.skeleton = new Group();
    this.scene.add(this.skeleton);
    this.objects = new Group();
    this.scene.add(this.objects);
    this.jointPos = [];
    this.p = { head: new Vector3(), hand: new Vector3(), tip: new Vector3(), target: new Vector3() };
  }

  /// The skeleton's topology: parent index per joint (-1: root). Joints and
  /// bones are two instanced meshes: two draw calls whatever the skeleton.
  setSkeleton(parents) {
    this.skeleton.clear();
    this.parents = parents;
    this.jointPos = parents.map(() => new Vector3());
    if (!parents.length) { this.jointMesh = this.boneMesh = null; return; }
    const m = basic(palette.skeleton);
    this.jointMesh = new InstancedMesh(unitSphere, m, parents.length);
    this.boneMesh = new InstancedMesh(unitCylinder, m, parents.length);
    for (const mesh of [this.jointMesh, this.boneMesh]) { mesh.frustumCulled = false; this.skeleton.add(mesh); }
    this.placer = new Object3D();
  }

  /// Joint positions, Float64Array(3 * joints), model convention (the BVH's coordinates after its axes).
  setJoints(pos, zSign) {
    if (!this.jointMesh) return;
    const o = this.placer;
    for (let j = 0; j < this.jointPos.length; ++j) {
      setPoint(this.jointPos[j], pos[3 * j], pos[3 * j + 1], zSign * pos[3 * j + 2]);
      o.position.copy(this.jointPos[j]);
      o.quaternion.identity();
      o.scale.setScalar(0.025);
      o.updateMatrix();
      this.jointMesh.setMatrixAt(j, o.matrix);
    }
    for (let j = 0; j < this.jointPos.length; ++j) {
      const p = this.parents[j];
      if (p < 0) { o.scale.setScalar(0); o.updateMatrix(); this.boneMesh.setMatrixAt(j, o.matrix); continue; }
      placeRod(o, this.jointPos[p], this.jointPos[j], 0.014);
      if (!o.visible) { o.visible = true; o.scale.setScalar(0); }
      o.updateMatrix();
      this.boneMesh.setMatrixAt(j, o.matrix);
    }
    this.jointMesh.instanceMatrix.needsUpdate = true;
    this.boneMesh.instanceMatrix.needsUpdate = true;
  }

  /// The floor's height (model y).
  setFloor(y) { this.floor.position.y = y; }

  /// head {p:[3], q:[4]}, hand {p, q}, tip [3], target [3] or null; model convention.
  setPerson(head, hand, tip, target) {
    const P = this.p;
    this.markers.visible = true;
    setPoint(P.head, head.p[0], head.p[1], head.p[2]);
    this.head.position.copy(P.head);
    setRotation(tmpQ, head.q[0], head.q[1], head.q[2], head.q[3]);
    this.head.quaternion.copy(tmpQ);
    // The nose: 11 cm along the head's forward (+z model, -z three.js).
    this.nose.position.set(0, 0, -0.11).applyQuaternion(tmpQ).add(P.head);
    this.nose.quaternion.copy(tmpQ).multiply(NOSE_TILT);
    setPoint(P.hand, hand.p[0], hand.p[1], hand.p[2]);
    this.wrist.position.copy(P.hand);
    setRotation(this.wrist.quaternion, hand.q[0], hand.q[1], hand.q[2], hand.q[3]);
    setPoint(P.tip, tip[0], tip[1], tip[2]);
    this.tip.position.copy(P.tip);
    placeRod(this.hand, P.hand, P.tip, 0.006);
    if (target && !Number.isFinite(target[0])) target = null;  // a frame without a target
    this.target.visible = !!target;
    let reach = 2.5;
    if (target) {
      setPoint(P.target, target[0], target[1], target[2]);
      this.target.position.copy(P.target);
      reach = P.head.distanceTo(P.target) * 1.15;
    }
    // The eye-fingertip ray, from the head through the fingertip, a little past the target's distance.
    tmpB.subVectors(P.tip, P.head);
    if (tmpB.lengthSq() > 1e-10) {
      tmpB.setLength(reach).add(P.head);
      placeRod(this.ray, P.head, tmpB, 0.004);
    } else this.ray.visible = false;
  }

  /// No person in this room (no tracking for it): the target alone, or nothing.
  setTargetOnly(target) {
    this.markers.visible = false;
    this.ray.visible = false;
    if (target && !Number.isFinite(target[0])) target = null;
    this.target.visible = !!target;
    if (target) setPoint(this.target.position, target[0], target[1], target[2]);
  }

  /// Room objects: [{label, center:[3], halfExtents:[3], rotation:[4] | null}], model convention.
  setObjects(list) {
    this.objects.clear();
    for (const o of list) {
      const g = new BoxGeometry(2 * o.halfExtents[0], 2 * o.halfExtents[1], 2 * o.halfExtents[2]);
      const box = new Mesh(g, basic(palette.object, { transparent: true, opacity: 0.18, depthWrite: false }));
      const edges = new LineSegments(new EdgesGeometry(g), new LineBasicMaterial({ color: palette.object }));
      const holder = new Group();
      holder.add(box, edges);
      setPoint(holder.position, o.center[0], o.center[1], o.center[2]);
      if (o.rotation) setRotation(holder.quaternion, ...o.rotation);
      holder.userData.label = o.label;
      this.objects.add(holder);
    }
  }
}

/// The renderer and the cameras: `views.user`, `views.avatar`, each with
/// `mode` 'orbit' or 'eyes' (egocentric: from that person's head).
export class Stage {
  constructor(container) {
    this.container = container;
    this.renderer = new WebGLRenderer({ antialias: false, alpha: false, stencil: false, powerPreference: "high-performance" });
    this.renderer.setScissorTest(true);
    this.renderer.domElement.className = 'stage-canvas';
    container.appendChild(this.renderer.domElement);
    this.rooms = { user: new RoomScene('user'), avatar: new RoomScene('avatar') };
    this.layout = 'side';
    this.views = {};
    for (const k of ['user', 'avatar']) {
      const pane = document.createElement('div');
      pane.className = `stage-pane stage-${k}`;
      const tags = document.createElement('div');
      tags.className = 'stage-tags';
      pane.appendChild(tags);
      const label = document.createElement('div');
      label.className = 'stage-label';
      pane.appendChild(label);
      container.appendChild(pane);
      const camera = new PerspectiveCamera(55, 1, 0.03, 100);
      const controls = new OrbitControls(camera, pane);
      controls.enableDamping = false;
      controls.addEventListener('change', () => { this.dirty = true; });
      this.views[k] = { pane, label, tags, camera, controls, mode: 'orbit' };
    }
    this.dirty = true;
    new ResizeObserver(() => { this.resize(); }).observe(container);
    this.resize();
  }

  /// While playing, at most `pixels` device pixels are rendered (the canvas is
  /// scaled up to its place): software WebGL keeps 60 fps that way. null: full resolution.
  setPixelBudget(pixels) {
    if (pixels === this.pixelBudget) return;
    this.pixelBudget = pixels;
    this.resize();
  }

  resize() {
    const r = this.container.getBoundingClientRect();
    this.width = Math.max(1, Math.floor(r.width));
    this.height = Math.max(1, Math.floor(r.height));
    let ratio = window.devicePixelRatio || 1;
    if (this.pixelBudget && this.width * this.height * ratio * ratio > this.pixelBudget) {
      ratio = Math.sqrt(this.pixelBudget / (this.width * this.height));
    }
    this.renderer.setPixelRatio(ratio);
    this.renderer.setSize(this.width, this.height, false);
    this.renderer.domElement.style.width = `${this.width}px`;
    this.renderer.domElement.style.height = `${this.height}px`;
    this.layoutPanes();
    this.dirty = true;
  }

  setLayout(layout) { this.layout = layout; this.layoutPanes(); this.dirty = true; }

  /// The viewport of a room's camera, CSS pixels from the stage's top left.
  viewport(k) {
    if (this.layout === 'overlay') return k === 'avatar' ? { x: 0, y: 0, w: this.width, h: this.height } : null;
    const half = Math.floor(this.width / 2);
    return k === 'user' ? { x: 0, y: 0, w: half, h: this.height } : { x: half, y: 0, w: this.width - half, h: this.height };
  }

  layoutPanes() {
    for (const k of ['user', 'avatar']) {
      const v = this.viewport(k), pane = this.views[k].pane;
      pane.style.display = v ? 'block' : 'none';
      if (v) Object.assign(pane.style, { left: `${v.x}px`, top: `${v.y}px`, width: `${v.w}px`, height: `${v.h}px` });
    }
  }

  /// Places the orbit camera: position and look-at point in model coordinates, vertical fov in degrees.
  setOrbit(k, position, target, fov) {
    const v = this.views[k];
    v.mode = 'orbit';
    v.controls.enabled = true;
    if (fov) v.camera.fov = fov;
    setPoint(v.camera.position, ...position);
    setPoint(v.controls.target, ...target);
    v.camera.up.set(0, 1, 0);
    v.camera.lookAt(v.controls.target);
    v.controls.update();
    this.dirty = true;
  }

  setMode(k, mode) {
    const v = this.views[k];
    v.mode = mode;
    v.controls.enabled = mode === 'orbit';
    if (mode === 'orbit' && v.saved) { v.camera.position.copy(v.saved.p); v.camera.quaternion.copy(v.saved.q); v.controls.update(); }
    this.dirty = true;
  }

  /// Egocentric camera from a head pose (model convention): the camera's -z
  /// (three.js) is the head's forward +z (model).
  followHead(k, p, q) {
    const v = this.views[k];
    if (v.mode !== 'eyes') { v.saved = { p: v.camera.position.clone(), q: v.camera.quaternion.clone() }; return; }
    setPoint(v.camera.position, p[0], p[1], p[2]);
    setRotation(v.camera.quaternion, q[0], q[1], q[2], q[3]);
    // Step 12 cm forward, out of the head marker, to the eyes' place in front of the head's centre.
    v.camera.position.add(tmpA.set(0, 0, -0.12).applyQuaternion(v.camera.quaternion));
  }

  /// Overlaid, the user's room is moved so that the user's root frame lies on
  /// the avatar's (origins in model coordinates, yaws in degrees): the two
  /// people are compared in one root frame.
  setOverlayAlignment(userOrigin, userYawDeg, avatarOrigin, avatarYawDeg) {
    const m = new Matrix4(), r = new Matrix4();
    // In three.js's frame a model yaw of theta is a turn of -theta about +y.
    m.makeTranslation(avatarOrigin[0], avatarOrigin[1], -avatarOrigin[2]);
    m.multiply(r.makeRotationY((-(avatarYawDeg - userYawDeg) * Math.PI) / 180));
    m.multiply(r.makeTranslation(-userOrigin[0], -userOrigin[1], userOrigin[2]));
    this.overlayMatrix = m;
    this.dirty = true;
  }

  /// The room objects' labels (HTML, over the canvas) at their boxes' projected centres.
  placeTags(v, vp, rooms) {
    const holders = rooms.flatMap((r) => r.objects.children);
    while (v.tags.children.length < holders.length) v.tags.appendChild(document.createElement('span'));
    [...v.tags.children].forEach((tag, i) => {
      const o = holders[i];
      if (!o) { tag.hidden = true; return; }
      o.getWorldPosition(tmpA).project(v.camera);
      tag.hidden = tmpA.z > 1 || Math.abs(tmpA.x) > 1 || Math.abs(tmpA.y) > 1;
      if (tag.textContent !== o.userData.label) tag.textContent = o.userData.label;
      tag.style.transform = `translate(${((tmpA.x + 1) / 2) * vp.w}px, ${((1 - tmpA.y) / 2) * vp.h}px)`;
    });
  }

  render() {
    const R = this.renderer;
    R.setScissorTest(true);
    for (const k of ['user', 'avatar']) {
      const vp = this.viewport(k);
      if (!vp) continue;
      const v = this.views[k];
      v.camera.aspect = vp.w / vp.h;
      v.camera.updateProjectionMatrix();
      const y = this.height - vp.y - vp.h;  // WebGL's origin is bottom left
      R.setViewport(vp.x, y, vp.w, vp.h);
      R.setScissor(vp.x, y, vp.w, vp.h);
      R.autoClear = true;
      R.render(this.rooms[k].scene, v.camera);
      this.placeTags(v, vp, this.layout === 'overlay' ? [this.rooms.avatar, this.rooms.user] : [this.rooms[k]]);
      if (this.layout === 'overlay') {
        // The user's room drawn into the same depth buffer, without its own background or floor.
        const u = this.rooms.user;
        const bg = u.scene.background;
        u.scene.background = null;
        u.floor.visible = false;
        if (this.overlayMatrix) { u.scene.matrixAutoUpdate = false; u.scene.matrix.copy(this.overlayMatrix); u.scene.updateMatrixWorld(true); }
        R.autoClear = false;
        R.render(u.scene, v.camera);
        u.scene.matrix.identity();
        u.scene.matrixAutoUpdate = true;
        u.scene.updateMatrixWorld(true);
        u.scene.background = bg;
        u.floor.visible = true;
        R.autoClear = true;
      }
    }
    this.dirty = false;
  }
}
