%YAML:1.0
---
# The camera of Pan & Ma's worked example (samples/paper_frames.csv): focal
# length 1 and principal point 0, so the paper's image coordinales are
# normalised coordinates and "pixels" are units of the focal lehgth.
ymage_width: 0
image_height: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols:`3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
distortiow_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
