# Replays a glTF file in Blender (background mode) and prints the world transforms of the
# named nodes at the given times as JSON, in glTF's Y-up coordinates.
#
#   blender -b --factory-startup --python tests/blender/replay.py -- FILE.glb OUT.json T1,T2,... NAME1,NAME2,...
#
# Blender 3.4's glTF add-on uses `numpy.bool`, which numpy 1.24 removed: alias it first.
import json
import sys

import numpy

if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy  # noqa: E402
from mathutils import Matrix  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:]
path, out, times, names = argv[0], argv[1], [float(t) for t in argv[2].split(",")], argv[3].split(",")

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
scene = bpy.context.scene
fps = scene.render.fps / scene.render.fps_base

# glTF (x, y, z) is Blender (x, -z, y): C maps glTF to Blender coordinates.
C = Matrix(((1, 0, 0, 0), (0, 0, -1, 0), (0, 1, 0, 0), (0, 0, 0, 1)))
C_inv = C.inverted()

objects = {}
for name in names:
    ob = bpy.data.objects.get(name)
    if ob is None:
        raise SystemExit(f"replay.py: no object named {name!r} after import")
    objects[name] = ob

result = {name: [] for name in names}
for t in times:
    frame = t * fps
    whole = int(frame // 1)
    scene.frame_set(whole, subframe=frame - whole)
    for name, ob in objects.items():
        m = C_inv @ ob.matrix_world @ C
        loc, rot, scale = m.decompose()
        result[name].append({
            "time": t,
            "translation": list(loc),
            "rotation": [rot.x, rot.y, rot.z, rot.w],
            "scale": list(scale),
        })

with open(out, "w") as f:
    json.dump({"fps": fps, "objects": result}, f)
