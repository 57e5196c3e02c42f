cam0:
  camera_model: pinhole
  intrinsics: [300.0, 300.0, 319.5, 239.5]
  distortion_model: equidistant
  distortion_coeffs: [0.01, -0.002, 0.0, 0.0]
  resolution: [640, 480]
