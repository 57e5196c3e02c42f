image_width: 64
image_height: 40
camera_name: horizon_sim
camera_matrix:
  rows: 3
  cols: 3
  data: [43.0095731275, 0, 31.5, 0, 43.0095731275, 19.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.3, 0.1, 0, 0, 0]
