# The tiny profile for tests: same keys as params.yaml, a few categories at low resolution.
render:
  seed: 11
  source: sim
  workers: 1
  categories: [mug, water_bottle, knife, ball]
  instance_scale: 0.5
  views_per_instance: 1
  depth_encoding: 16UC1
  physics_rate_hz: 240
  settle_steps: 60
  camera:
    width: 160
    height: 120
    focal_px: 131.25
    near_m: 0.1
    far_m: 6.0
    distance_m: {low: 0.5, high: 0.8}
    elevation_deg: {low: 25.0, high: 60.0}
    target_jitter_m: 0.02
  lighting:
    elevation_deg: {low: 30.0, high: 80.0}
    ambient: {low: 0.35, high: 0.6}
    diffuse: {low: 0.4, high: 0.7}
    specular: {low: 0.05, high: 0.4}
    shadow_probability: 0.5
  sensor:
    enabled: true
    axial_noise_a: 0.0012
    axial_noise_b: 0.0019
    axial_noise_z0: 0.4
    baseline_m: 0.075
    disparity_step_px: 0.125
    min_range_m: 0.45
    max_range_m: 4.0
    material_dropout: {glass: 0.75, metal: 0.35, porcelain: 0.03, plastic: 0.02, carton: 0.01, wood: 0.01}
    dropout_blob_px: 1.0
    edge_threshold_m: 0.02
    edge_dropout: 0.5
    flying_pixel: 0.3
    rgb_noise_sigma: 2.0
  mcap:
    directory: data/external/recordings
    labels: data/external/labels.yaml
    color_topic: /camera/color/image_raw
    depth_topic: /camera/depth/image_raw
    camera_info_topic: /camera/color/camera_info
    mask_topic: ""
    pose_topic: ""
    max_sync_ns: 20000000
    frame_stride: 1
report:
  contact_sheet_captures: 4
  seed: 7
