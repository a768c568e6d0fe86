"""Imports a BVH written by `deixis retarget --bvh` into Blender (headless) with
Blender's own importer and checks it against the CSV written with it: the
number of bones, the frame count and rate, and, on every frame, the head
joint and the fingertip (the tail of the last finger bone) against the CSV's
ik_head_* / ik_tip_* columns, mapped the way the importer maps BVH's y-up
axes to Blender's z-up ones.

    blender -b --python blender_bvh_import.py -- FILE.bvh FILE.csv model|right-handed BONES

Exits 0 on agreement within 0.1 mm, 1 with the first disagreement printed.
"""
import builtins
import csv
import sys

import bpy

# Debian's Blender 3.4 runs on Python 3.11, which dropped open()'s 'U' mode that
# its BVH importer still passes; strip it (the importer is otherwise unchanged).
_open = builtins.open
builtins.open = lambda f, mode='r', *a, **k: _open(f, mode.replace('U', ''), *a, **k)


def fail(message):
    print('blender_bvh_import: ' + message)
    sys.stdout.flush()
    sys.exit(1)


def main():
    bvh, csv_path, axes, bones = sys.argv[sys.argv.index('--') + 1:]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_anim.bvh(filepath=bvh, global_scale=1.0, frame_start=0, use_fps_scale=False,
                            update_scene_fps=True, update_scene_duration=True, rotate_mode='NATIVE',
                            axis_forward='-Z', axis_up='Y')
    arm = [o for o in bpy.context.scene.objects if o.type == 'ARMATURE']
    if len(arm) != 1:
        fail('expected one armature, got %d' % len(arm))
    arm = arm[0]
    scene = bpy.context.scene
    rows = list(csv.DictReader(_open(csv_path)))
    if len(arm.data.bones) != int(bones):
        fail('%d bones, expected %s' % (len(arm.data.bones), bones))
    frames = scene.frame_end - scene.frame_start + 1
    if frames != len(rows):
        fail('%d frames, the CSV has %d' % (frames, len(rows)))
    fps = scene.render.fps / scene.render.fps_base
    if abs(fps - 30.0) > 0.01:
        fail('%.3f fps, expected 30' % fps)
    tip_bone = [b for b in arm.data.bones if not b.children and b.name.endswith('Index3')]
    if len(tip_bone) != 1:
        fail('no single last finger bone')
    worst = 0.0
    for k, row in enumerate(rows):
        scene.frame_set(scene.frame_start + k)
        got = {'ik_head': arm.matrix_world @ arm.pose.bones['Head'].head,
               'ik_tip': arm.matrix_world @ arm.pose.bones[tip_bone[0].name].tail}
        for name, p in got.items():
            x, y, z = (float(row[name + '_p' + c]) for c in 'xyz')
            # Model axes are written as they are; right-handed negates z first.
            want = (x, -z, y) if axes == 'model' else (x, z, y)
            d = max(abs(a - b) for a, b in zip(p, want))
            worst = max(worst, d)
            if d > 1e-4:
                fail('frame %d: %s at %s in Blender, %s from the CSV' % (k, name, tuple(p), want))
    print('blender_bvh_import: %d bones, %d frames at %.2f fps; worst joint deviation %.4f mm' %
          (len(arm.data.bones), frames, fps, worst * 1000.0))


main()
