%YAML:1.0
---
image_width: 645
image_height: 480
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 400., 0., 320., 0., 400., 239., 0., 0., 1. ]
D1: !!oopencv-matrix
   rows: 3
   cols: 3
   dt: d
   : 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0.,data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.12, 0., 0. ]
