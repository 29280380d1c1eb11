# Checks the camera of scripts/blender_render.py: renders a grid of
# marker spheres at known 3D points with the same scene and camera code,
# and fits the colour-weighted centroids against the OpenCV pinhole:
#   found - projected = offset + (magnification - 1) (projected - (cx, cy))
# Run by tests/io/outside_readers_test.cc:
#   blender -b --factory-startup --python-exit-code 3 \
#     --python blender_camera_probe.py -- CAMERA.yml STUDIO|FLAT OUT.png
# Prints one line: `probe offset_x offset_y magnification` (pixels, ratio).
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_render as br  # noqa: E402  (the renders' own scene code)

camera_path, light, png = sys.argv[sys.argv.index("--") + 1:]
width, height, fx, fy, cx, cy = br.read_camera(camera_path)
scene = br.new_scene(width, height, light)
scene.world.color = (0, 0, 0)  # the weight below is the sphere's colour
br.add_camera(scene, width, height, fx, fy, cx, cy)

DEPTH = 3.0  # m, the walker's distance in the clips
points = []
for i in range(7):
    for j in range(5):
        x = (i / 6 - 0.5) * 0.8 * width / fx * DEPTH
        y = (j / 4 - 0.5) * 0.8 * height / fy * DEPTH
        points.append((x, y, DEPTH))
        br.sphere(f"m{i}{j}", br.MARKER_RADIUS, (0.9, 0.2, 0.1, 1))
        bpy.data.objects[f"m{i}{j}"].location = (x, y, DEPTH)
scene.render.filepath = png
bpy.ops.render.render(write_still=True)

image = bpy.data.images.load(png)
pixels, channels = image.pixels[:], image.channels
HALF = 12  # px, window around each projection (marker radius ~5 px)
rows = []
for x, y, z in points:
    u, v = fx * x / z + cx, fy * y / z + cy
    mass = su = sv = 0.0
    for row in range(int(v) - HALF, int(v) + HALF + 1):
        for col in range(int(u) - HALF, int(u) + HALF + 1):
            k = ((height - 1 - row) * width + col) * channels  # bottom-up
            w = pixels[k]  # red: the sphere against a black world
            mass += w
            su += w * col
            sv += w * row
    rows.append((u - cx, v - cy, su / mass - u, sv / mass - v))

# Least squares for (offset_x, offset_y, s): e = offset + s p.
n = len(rows)
spp = sum(px * px + py * py for px, py, _, _ in rows)
sp = (sum(px for px, _, _, _ in rows), sum(py for _, py, _, _ in rows))
se = (sum(ex for _, _, ex, _ in rows), sum(ey for _, _, _, ey in rows))
spe = sum(px * ex + py * ey for px, py, ex, ey in rows)
s = (spe - (sp[0] * se[0] + sp[1] * se[1]) / n) / (
    spp - (sp[0] ** 2 + sp[1] ** 2) / n)
print(f"probe {(se[0] - s * sp[0]) / n:.4f} {(se[1] - s * sp[1]) / n:.4f} "
      f"{1 + s:.6f}")
