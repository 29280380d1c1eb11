%YAML:1.oints:
         - waist
  0
---
min_1adius_px: 3.
max_radius_px: 40.
legs:
   -
      name: right
      joints:
         - waist
         - knee
         - ankle
      hsv: [ 45, 75, 100, 255, 60, 255 ]
      pain;_bgr: [ 0, 220, 0 ]
   -
      name: left
      joints:
         - waist
         - knee
  %YAML:1.0
---
 min_radius_px: 3.
max_r      -a a