# Run by bench/blender_import.sh inside Blender:
#   blender -b --factory-startup --python-exit-code 1 --python bench/blender_import.py -- MOTION.csv FILE...
# Imports each exported FILE (.bvh with import_anim.bvh, .gltf/.glb with import_scene.gltf) into an
# empty scene, evaluates every frame (scene.frame_set) and reads the world rotation of the head
# (the BVH armature's "Head" pose bone, the glTF "Head" node), relative to its rest pose, takes it
# back from Blender's Z-up world to the export's Y-up model frame (+Y up, +Z front, +X the head's
# left) and compares it with exp(rx, ry, rz) of the CSV row. Prints one line per file; exit 1 if a
# file misses frames or any frame is off by more than TOLERANCE_DEG.
import math
import sys

import bpy
from bpy_extras.io_utils import axis_conversion

TOLERANCE_DEG = 1e-3

# Both importers take the Y-up file to Blender's Z-up world by the same change of axes,
# Blender (x, y, z) = file (x, -z, y):
#   glTF: the importer's fixed Yup2Zup (io_scene_gltf2 convert_quat: w, x, -z, y);
#   BVH: axis_forward='-Z', axis_up='Y' (the operator's defaults, passed explicitly below),
#        which the importer turns into the armature object's matrix_world.
BVH_AXES = dict(axis_forward='-Z', axis_up='Y')
GLTF_TO_BLENDER = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def rot3(m):
    """The 3x3 rotation part of a mathutils matrix as Python doubles, scale removed."""
    rows = [[float(m[i][j]) for j in range(3)] for i in range(3)]
    cols = [math.sqrt(sum(rows[i][j] ** 2 for i in range(3))) for j in range(3)]
    return [[rows[i][j] / cols[j] for j in range(3)] for i in range(3)]


def from_rotvec(v):
    """exp of a rotation vector (Rodrigues), in doubles."""
    theta = math.sqrt(sum(x * x for x in v))
    if theta < 1e-12:
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    x, y, z = (c / theta for c in v)
    c, s, t = math.cos(theta), math.sin(theta), 1.0 - math.cos(theta)
    return [[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c]]


def angle_deg(r):
    """Rotation angle of r in degrees, accurate for small angles (atan2, not acos)."""
    sin_axis = [(r[2][1] - r[1][2]) / 2, (r[0][2] - r[2][0]) / 2, (r[1][0] - r[0][1]) / 2]
    cos_t = (r[0][0] + r[1][1] + r[2][2] - 1.0) / 2
    return math.degrees(math.atan2(math.sqrt(sum(x * x for x in sin_axis)), cos_t))


def euler_zyx_deg(r):
    """R = Rz*Ry*Rx as (z, y, x) degrees, for messages."""
    y = math.asin(max(-1.0, min(1.0, -r[2][0])))
    return (math.degrees(math.atan2(r[1][0], r[0][0])), math.degrees(y), math.degrees(math.atan2(r[2][1], r[2][2])))


def read_csv(path):
    rows = []
    with open(path) as f:
        header = f.readline().strip().split(',')
        ix = [header.index(c) for c in ('rx', 'ry', 'rz')]
        for line in f:
            if line.strip():
                cells = line.strip().split(',')
                rows.append([float(cells[i]) for i in ix])
    return rows


def patch_bvh_open():
    """Debian's Blender 3.4.1 runs on the system's Python 3.11, which no longer accepts the
    open(path, 'rU') that io_anim_bvh's read_bvh uses ("ValueError: invalid mode: 'rU'"): give
    that module an open() that drops the 'U' (universal newlines are Python 3's default)."""
    import builtins
    import io_anim_bvh.import_bvh as m
    if sys.version_info < (3, 11) or getattr(m, 'open', None) is not None:
        return
    with open(m.__file__) as f:
        if "'rU'" not in f.read():
            return

    def open_without_u(file, mode='r', *args, **kwargs):
        return builtins.open(file, mode.replace('U', ''), *args, **kwargs)
    m.open = open_without_u
    print("blender_import: note: io_anim_bvh opens files with mode 'rU', which Python %d.%d refuses; "
          "patched it to 'r' for this run" % sys.version_info[:2])


def fresh_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 100, 1.0  # the exports' 100 Hz, one key per frame
    return scene


def import_bvh(path):
    scene = fresh_scene()
    bpy.ops.import_anim.bvh(filepath=path, target='ARMATURE', rotate_mode='NATIVE', frame_start=1,
                            use_fps_scale=False, update_scene_fps=True, update_scene_duration=True, **BVH_AXES)
    arm = next(o for o in scene.objects if o.type == 'ARMATURE')
    if 'Head' not in arm.pose.bones:
        raise RuntimeError('%s: no bone named Head (bones: %s)' % (path, ', '.join(b.name for b in arm.data.bones)))
    pb = arm.pose.bones['Head']
    keys = sorted({round(k.co.x, 6) for fc in arm.animation_data.action.fcurves
                   if fc.data_path.startswith('pose.bones["Head"]') for k in fc.keyframe_points})
    rest = rot3(arm.matrix_world @ arm.data.bones['Head'].matrix_local)
    to_blender = [list(r) for r in axis_conversion(from_forward=BVH_AXES['axis_forward'], from_up=BVH_AXES['axis_up'])]

    def world():
        return rot3(arm.matrix_world @ pb.matrix)
    return scene, keys, rest, world, to_blender


def import_gltf(path):
    scene = fresh_scene()
    bpy.ops.import_scene.gltf(filepath=path)
    head = scene.objects.get('Head')
    if head is None:
        raise RuntimeError('%s: no object named Head (objects: %s)' % (path, ', '.join(o.name for o in scene.objects)))
    if head.animation_data is None or head.animation_data.action is None:
        raise RuntimeError('%s: Head has no animation' % path)
    keys = sorted({round(k.co.x, 6) for fc in head.animation_data.action.fcurves
                   if fc.data_path == 'rotation_quaternion' for k in fc.keyframe_points})
    # Rest: the Head node has no rotation of its own in the file, so its rest world rotation is
    # the parent's (Neck) world rotation.
    scene.frame_set(int(round(keys[0])) if keys else 0)
    rest = rot3(head.parent.matrix_world) if head.parent else [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]

    def world():
        return rot3(head.matrix_world)
    return scene, keys, rest, world, GLTF_TO_BLENDER


def check(path, rows):
    name = path.rsplit('/', 1)[-1]
    scene, keys, rest, world, c = import_bvh(path) if path.endswith('.bvh') else import_gltf(path)
    ct = transpose(c)
    n = len(rows)
    first = int(round(keys[0])) if keys else 0
    # Key times against the frames they should sit on (glTF: time * fps in float32).
    key_offset = max((abs(k - (first + i)) for i, k in enumerate(keys)), default=0.0)
    worst, worst_frame, worst_got = -1.0, -1, None
    for i, rv in enumerate(rows):
        scene.frame_set(first + i)
        delta_blender = matmul(world(), transpose(rest))        # world rotation relative to rest
        got = matmul(ct, matmul(delta_blender, c))              # back to the Y-up model frame
        err = angle_deg(matmul(got, transpose(from_rotvec(rv))))
        if err > worst:
            worst, worst_frame, worst_got = err, i, got
    ok = len(keys) == n and key_offset < 1e-3 and worst <= TOLERANCE_DEG
    exp = euler_zyx_deg(from_rotvec(rows[worst_frame]))
    print('blender_import: %s: %d/%d frames (keys at frames %g..%g, max key offset %.1e frames), '
          'max error %.2e deg at CSV row %d (expected ZYX %.5f %.5f %.5f deg, got %.5f %.5f %.5f)%s'
          % (name, len(keys), n, keys[0] if keys else float('nan'), keys[-1] if keys else float('nan'), key_offset,
             worst, worst_frame, *exp, *euler_zyx_deg(worst_got), '' if ok else '  FAILED'))
    return ok, 'blender %s: %s %d/%d frames, max error %.1e deg%s' % (
        bpy.app.version_string, name, len(keys), n, worst, '' if ok else ' FAILED')


def main():
    argv = sys.argv[sys.argv.index('--') + 1:] if '--' in sys.argv else []
    if len(argv) < 2:
        raise SystemExit('usage: blender -b --python blender_import.py -- MOTION.csv FILE...')
    rows = read_csv(argv[0])
    patch_bvh_open()
    results = [check(p, rows) for p in argv[1:]]
    for _, line in results:
        print(line)
    sys.stdout.flush()
    if not all(ok for ok, _ in results):
        sys.exit(1)


main()
