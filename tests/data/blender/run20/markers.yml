%YAML:1.0
---
min_radius_px: 3.
max_radius_px: 40.
legs:
   -
      name: right
      joints:
         - waist
         - knee
         - ankle
      hsv: [ 45, 75, 100, 255, 60, 255 ]
      paint_bgr: [ 0, 220, 0 ]
   -
      name: left
      joints:
         - waist
         - knee
         - ankle
      hsv: [ 140, 170, 100, 255, 60, 255 ]
      paint_bgr: [ 220, 0, 220 ]
