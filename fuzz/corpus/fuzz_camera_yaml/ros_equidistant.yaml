image_width: 64
image_height: 40
camera_name: horizon_sim
camera_matrix:
  rows: 3
  cols: 3
  data: [22.9183118052, 0, 31.5, 0, 22.9183118052, 19.5, 0, 0, 1]
distortion_model: equidistant
distortion_coefficients:
  rows: 1
  cols: 4
  data: [0, 0, 0, 0]
