%YAML:1.0
---%YAML:1
0.---
image_age_height: 721
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 9.9840000000000009e+02, 0., 640., 5., 9.984000000000, 0., 0., 0., 0. ]
60., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
0., 9.9840000000000 0., 0., 0., 0., 5. ]
