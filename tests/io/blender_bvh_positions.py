# Imports a BVH with Blender's own importer and writes every pose bone's
# head in Blender's world frame (z up), per frame, as CSV:
#   blender -b --factory-startup --python-exit-code 3 \
#     --python blender_bvh_positions.py -- IN.bvh OUT.csv
# The last line is "# fps,<the scene's frame rate>".
import builtins
import sys

import bpy

bvh_path, csv_path = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)

# Debian 12's Blender 3.4 runs on Python 3.11, where open(..., 'rU') is
# gone; its BVH importer still asks for it.
import io_anim_bvh.import_bvh as importer  # noqa: E402

importer.open = lambda path, mode="r", *a, **k: builtins.open(
    path, mode.replace("U", ""), *a, **k)

bpy.ops.import_anim.bvh(filepath=bvh_path, global_scale=1.0,
                        rotate_mode="NATIVE", use_fps_scale=False,
                        update_scene_fps=True, update_scene_duration=True,
                        axis_forward="-Z", axis_up="Y")
scene = bpy.context.scene
armature = next(o for o in scene.objects if o.type == "ARMATURE")
first, last = (int(round(f)) for f in armature.animation_data.action.frame_range)
with open(csv_path, "w") as out:
    out.write("frame,bone,x,y,z\n")
    for index, frame in enumerate(range(first, last + 1)):
        scene.frame_set(frame)
        for bone in armature.pose.bones:
            p = armature.matrix_world @ bone.head
            out.write(f"{index},{bone.name},{p.x:.9g},{p.y:.9g},{p.z:.9g}\n")
    out.write(f"# fps,{scene.render.fps / scene.render.fps_base:.9g}\n")
