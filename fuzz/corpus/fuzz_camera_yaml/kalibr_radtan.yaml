cam0:
  camera_model: pinhole
  intrinsics: [1290.0, 1291.0, 959.5, 599.5]
  distortion_model: radtan
  distortion_coeffs: [-0.05, 0.01, 0.0, 0.0]
  resolution: [1920, 1200]
  T_cam_imu:
  - [0.0, 1.0, 0.0, 0.01]
  - [0.0, 0.0, 1.0, 0.0]
  - [1.0, 0.0, 0.0, 0.02]
  - [0.0, 0.0, 0.0, 1.0]
