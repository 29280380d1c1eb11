# Renders a walker's markers with Blender (Workbench engine, studio light,
# 3D spheres and limbs, z-buffer occlusion, 8x anti-aliasing): a clip made
# by other means than `coplanar synth`'s 2D drawing, from a truth.csv.
# Run by scripts/render-blender:
#   blender -b --factory-startup --python-exit-code 3 \
#     --python blender_render.py -- TRUTH.csv CAMERA.yml MARKERS.yml FRAMES_DIR
# Writes FRAMES_DIR/00000.png ... and FRAMES_DIR/visible.csv (per marker and
# frame: 1 when the marker's own sphere is the nearest surface on the ray
# through its centre).
import csv
import math
import os
import re
import sys

import bpy
from mathutils import Vector

# --- Inputs ---------------------------------------------------------------


def yaml_matrix(text, key):
    """The `data: [...]` numbers of an OpenCV matrix."""
    m = re.search(key + r":[^\[]*?data:\s*\[([^\]]*)\]", text, re.S)
    return [float(v) for v in m.group(1).replace("\n", " ").split(",")]


def yaml_scalar(text, key):
    return float(re.search(r"^" + key + r":\s*([-0-9.eE+]+)", text,
                           re.M).group(1))


def read_camera(camera_path):
    """(width, height, fx, fy, cx, cy) of an OpenCV camera.yml."""
    text = open(camera_path).read()
    width = int(yaml_scalar(text, "image_width"))
    height = int(yaml_scalar(text, "image_height"))
    K = yaml_matrix(text, "camera_matrix")
    if any(abs(d) > 1e-12
           for d in yaml_matrix(text, "distortion_coefficients")):
        sys.exit("blender_render.py: " + camera_path +
                 ": Blender's camera has no lens distortion; use k1 = 0")
    return width, height, K[0], K[4], K[2], K[5]

def read_leg_colours(markers_path):
    """Marker colours (paint_bgr) per leg as Blender RGBA."""
    leg_colour = {}
    for name, bgr in re.findall(
            r"name:\s*(\w+).*?paint_bgr:\s*\[\s*([0-9., ]+)\]",
            open(markers_path).read(), re.S):
        b, g, r = (float(v) / 255 for v in bgr.split(","))
        leg_colour[name] = (r, g, b, 1)
    return leg_colour


def read_points(truth_path):
    """points[frame][(leg, joint)] = Vector, OpenCV camera frame (x right,
    y down, z forward), metres."""
    points = {}
    with open(truth_path) as f:
        for row in csv.DictReader(f):
            frame = int(row["frame"])
            points.setdefault(frame, {})[(row["leg"], row["joint"])] = Vector(
                (float(row["x"]), float(row["y"]), float(row["z"])))
    return points

# --- Scene ----------------------------------------------------------------
# Blender's world is the OpenCV camera frame itself; the camera sits at the
# origin turned 180 degrees about x (Blender cameras look down -z, y up).
MARKER_RADIUS = 0.022  # m, synth's default marker
THIGH_RADIUS, SHANK_RADIUS = 0.065, 0.05  # m, limb surface below a marker
SKIN = (0.18, 0.22, 0.32, 1)  # dark trousers
SHIRT = (0.25, 0.42, 0.62, 1)



def new_scene(width, height, light="STUDIO"):
    """An empty Workbench scene of the image's size. `light`: STUDIO (the
    clips: view-space studio light, shaded spheres) or FLAT (no shading)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.display.render_aa = "8"
    shading = scene.display.shading
    shading.light = light
    shading.color_type = "OBJECT"
    shading.show_shadows = False
    shading.show_cavity = False
    scene.world = bpy.data.worlds.new("world")
    scene.world.color = (0.55, 0.55, 0.52)
    scene.view_settings.view_transform = "Standard"
    return scene


def add_camera(scene, width, height, fx, fy, cx, cy):
    """The OpenCV pinhole (fx, fy, cx, cy) as the scene's camera, at the
    origin of a world that is the OpenCV camera frame."""
    cam_data = bpy.data.cameras.new("camera")
    cam_data.sensor_fit = "HORIZONTAL"
    cam_data.sensor_width = 36.0
    cam_data.lens = fx * cam_data.sensor_width / width
    scene.render.pixel_aspect_y = fx / fy
    # OpenCV puts pixel centres on integers, Blender on half-integers: the
    # principal point (cx, cy) is at (cx + 0.5, cy + 0.5) of Blender's image.
    size = max(width, height)
    cam_data.shift_x = (width / 2 - (cx + 0.5)) / size
    cam_data.shift_y = ((cy + 0.5) - height / 2) / size
    cam_data.clip_start, cam_data.clip_end = 0.05, 100
    camera = bpy.data.objects.new("camera", cam_data)
    camera.rotation_euler = (math.pi, 0, 0)
    scene.collection.objects.link(camera)
    scene.camera = camera


def new_object(name, mesh_op, colour, **kw):
    mesh_op(**kw)
    obj = bpy.context.active_object
    obj.name = name
    obj.color = colour
    return obj


def sphere(name, radius, colour):
    return new_object(name, bpy.ops.mesh.primitive_uv_sphere_add, colour,
                      radius=radius, segments=48, ring_count=24)


def cylinder(name, radius, colour):
    return new_object(name, bpy.ops.mesh.primitive_cylinder_add, colour,
                      radius=radius, depth=1.0, vertices=32)


def place_cylinder(obj, a, b):
    """The unit-depth cylinder `obj` from a to b."""
    axis = b - a
    obj.location = (a + b) / 2
    obj.scale = (1, 1, max(axis.length, 1e-6))
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = Vector((0, 0, 1)).rotation_difference(axis)


def behind(p, depth):
    """p moved `depth` metres further along its viewing ray."""
    return p + p.normalized() * depth


def render_clip(truth_path, camera_path, markers_path, frames_dir):
    width, height, fx, fy, cx, cy = read_camera(camera_path)
    leg_colour = read_leg_colours(markers_path)
    points = read_points(truth_path)
    frames = sorted(points)
    legs = sorted({leg for p in points.values() for leg, _ in p})
    scene = new_scene(width, height)
    add_camera(scene, width, height, fx, fy, cx, cy)

    # Per leg: a marker sphere per joint, and limbs whose front surface is
    # under the markers (the axis behind each marker along its viewing ray).
    limbs = []
    for leg in legs:
        for joint in ("waist", "knee", "ankle"):
            sphere(f"{leg}_{joint}", MARKER_RADIUS, leg_colour[leg])
        limbs.append((leg, "waist", "knee", THIGH_RADIUS,
                      cylinder(f"{leg}_thigh", THIGH_RADIUS, SKIN)))
        limbs.append((leg, "knee", "ankle", SHANK_RADIUS,
                      cylinder(f"{leg}_shank", SHANK_RADIUS, SKIN)))
        sphere(f"{leg}_knee_joint", SHANK_RADIUS, SKIN)
        sphere(f"{leg}_hip_joint", THIGH_RADIUS, SKIN)
    torso = cylinder("torso", 0.16, SHIRT)
    head = sphere("head", 0.11, (0.8, 0.6, 0.5, 1))
    floor = new_object("floor", bpy.ops.mesh.primitive_plane_add,
                       (0.42, 0.42, 0.40, 1), size=60)


    # The floor: below the lowest ankle marker of the clip (camera y is down).
    floor_y = max(p[(leg, "ankle")].y for p in points.values() for leg in legs
                  if (leg, "ankle") in p) + MARKER_RADIUS + 0.03
    floor.location = (0, floor_y, 0)
    floor.rotation_euler = (math.pi / 2, 0, 0)

    os.makedirs(frames_dir, exist_ok=True)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    with open(os.path.join(frames_dir, "visible.csv"), "w") as vis:
        vis.write("frame,leg,joint,visible\n")
        for index, frame in enumerate(frames):
            p = points[frame]
            for leg in legs:
                for joint in ("waist", "knee", "ankle"):
                    bpy.data.objects[f"{leg}_{joint}"].location = p[(leg, joint)]
            for leg, top, bottom, radius, obj in limbs:
                place_cylinder(obj, behind(p[(leg, top)], radius),
                               behind(p[(leg, bottom)], radius))
                bpy.data.objects[f"{leg}_knee_joint"].location = behind(
                    p[(leg, "knee")], SHANK_RADIUS)
                bpy.data.objects[f"{leg}_hip_joint"].location = behind(
                    p[(leg, "waist")], THIGH_RADIUS)
            hips = [behind(p[(leg, "waist")], THIGH_RADIUS) for leg in legs]
            pelvis = sum(hips, Vector()) / len(hips)
            up = Vector((0, -1, 0))
            place_cylinder(torso, pelvis + 0.02 * up, pelvis + 0.55 * up)
            head.location = pelvis + 0.7 * up
            scene.render.filepath = os.path.join(frames_dir, f"{index:05d}.png")
            bpy.ops.render.render(write_still=True)
            depsgraph.update()
            for leg in legs:
                for joint in ("waist", "knee", "ankle"):
                    centre = p[(leg, joint)]
                    hit, _, _, _, obj, _ = scene.ray_cast(
                        depsgraph, Vector((0, 0, 0)), centre.normalized())
                    seen = hit and obj.name == f"{leg}_{joint}"
                    vis.write(f"{index},{leg},{joint},{int(seen)}\n")


if __name__ == "__main__":
    render_clip(*sys.argv[sys.argv.index("--") + 1:])
