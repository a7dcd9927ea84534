image_width: 640
image_height: 480
camera_name: left
camera_matrix:
  rows: 3
  cols: 3
  data: [535.9, 0, 342.3, 0, 535.9, 235.6, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.266, -0.0386, 0.00178, -0.00028, 0.238]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [535.9, 0, 342.3, 0, 0, 535.9, 235.6, 0, 0, 0, 1, 0]
