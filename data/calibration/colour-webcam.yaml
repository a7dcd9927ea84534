%YAML:1.0
---
image_width: 320
image_height: 240
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 3.0020864504962299e+02, 0., 1.5974127135270615e+02, 0.,
       3.0021184075338113e+02, 1.1933448506162837e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.0072864547287350e-01, 5.3419638811381162e-02,
       1.0084399135687817e-05, 1.2383714773808616e-04, 0. ]
