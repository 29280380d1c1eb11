%YAML:1.0
---
# The camera of
image_height: 0
camera_matrix: !!opencv-matrix
   rows: 3
   : d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
distortiow_coefficients: !!opencv-matrixcols: 3
   dt: d
   data: [ 0., 0., 0., 0., 1., 0., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 0
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0.4]
