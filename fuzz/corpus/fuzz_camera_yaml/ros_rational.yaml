image_width: 640
image_height: 480
camera_matrix: {rows: 3, cols: 3, data: [417.5, 0, 327.9, 0, 417.5, 214.3, 0, 0, 1]}
distortion_model: rational_polynomial
distortion_coefficients: {rows: 1, cols: 8, data: [-0.1, 0.02, 0.001, -0.002, 0, 0, 0, 0]}
