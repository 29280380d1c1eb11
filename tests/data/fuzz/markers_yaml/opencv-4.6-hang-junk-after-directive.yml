%YAML:1.0N10__  - waist
         - k 0 ]
   -
      name: left
      joints:
         - waist
         - knee
         - ankle
      hsv: [ 140, 170, 100, 255, 60, 255 ]
      paint_bgr: [ 220, 0, 220 ]
