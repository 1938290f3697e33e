# holigrasp parameters: one section per stage, each validated on load by its model in src/holigrasp/schema/.
# Lengths in metres, angles in degrees, times in seconds.

render:
  seed: 20190101            # base seed: instances, poses, cameras, lights, sensor noise
  source: sim               # sim = render the catalogue in pybullet; mcap = ingest recordings (see mcap:)
  workers: 2               # rendering processes; the output does not depend on it
  categories: null          # null = every catalogue category; a list restricts the dataset
  instance_scale: 1.0       # instances per category = round(catalogue count * scale), at least 1
  views_per_instance: 4     # captures per instance (66 instances x 4 = 264, the thesis had 265)
  depth_encoding: 16UC1     # 16UC1 = uint16 millimetres (Kinect native), 32FC1 = float32 metres
  physics_rate_hz: 240      # fixed physics time step = 1 / rate
  settle_steps: 240         # steps the dropped object settles for before capture
  camera:
    width: 640
    height: 480
    focal_px: 525.0         # fx = fy, Kinect v1 colour camera at 640x480
    near_m: 0.1             # OpenGL clip planes of the renderer
    far_m: 6.0
    distance_m: {low: 0.5, high: 0.8}    # camera to target; Kinect v1 minimum range is ~0.45 m
    elevation_deg: {low: 25.0, high: 60.0}
    target_jitter_m: 0.02   # the look-at point wanders this much around the object centre
  lighting:
    elevation_deg: {low: 30.0, high: 80.0}
    ambient: {low: 0.35, high: 0.6}
    diffuse: {low: 0.4, high: 0.7}
    specular: {low: 0.05, high: 0.4}
    shadow_probability: 0.5
  sensor:
    enabled: true           # false = ideal depth and colour (geometry tests)
    axial_noise_a: 0.0012   # sigma_z(z) = a + b (z - z0)^2  (Nguyen et al. 2012, Kinect v1)
    axial_noise_b: 0.0019
    axial_noise_z0: 0.4
    baseline_m: 0.075       # projector-camera baseline; sets the disparity quantisation
    disparity_step_px: 0.125  # Kinect v1 disparity resolution (1/8 px); 0 = no quantisation
    min_range_m: 0.45
    max_range_m: 4.0
    material_dropout:       # share of a material's pixels that return no depth
      glass: 0.75
      metal: 0.35
      porcelain: 0.03
      plastic: 0.02
      carton: 0.01
      wood: 0.01
    dropout_blob_px: 3.0    # spatial correlation (Gaussian sigma, px) of the dropout holes
    edge_threshold_m: 0.02  # a depth jump above this between neighbours is an edge
    edge_dropout: 0.5       # share of edge pixels that return no depth
    flying_pixel: 0.3       # share of the remaining edge pixels mixed between both sides
    rgb_noise_sigma: 2.0    # Gaussian colour noise, 8-bit levels
  mcap:                     # used only with source: mcap
    directory: data/external/recordings   # *.mcap, *.mcap.zstd and rosbag2 bag directories recorded elsewhere
    labels: data/external/labels.yaml     # recording name -> {category: ..., object_id: ..., preset: ...}
    preset: generic         # the driver's topics: generic (/camera/...), realsense, azure_kinect, orbbec
    color_topic: null       # null = the preset's; a name here overrides it (recordings without a preset label)
    depth_topic: null
    camera_info_topic: null
    mask_topic: ""          # "" = the recordings carry no ground-truth mask
    pose_topic: ""          # camera pose (geometry_msgs/PoseStamped), "" = unknown
    max_sync_ns: 20000000   # colour and depth further apart than this (20 ms) are not paired
    frame_stride: 1         # keep every n-th synchronised frame

segment:
  seed: 3                   # open3d RANSAC / DBSCAN seed
  workers: 2                # processes; the output does not depend on it
  strict: false             # true = a capture that cannot be segmented fails the stage
  plane_distance_m: 0.006   # RANSAC inlier distance of the support plane (~2x Kinect noise at 0.8 m)
  plane_iterations: 500
  min_plane_fraction: 0.2   # below this share of valid pixels on the plane: "no_plane"
  min_height_m: 0.006       # points this far above the plane and more belong to objects
  max_height_m: 0.6
  dbscan_eps_m: 0.015       # Euclidean clustering neighbourhood
  dbscan_min_points: 10
  min_object_points: 150    # smaller object clusters: "too_few_points"
  normal_radius_m: 0.012    # normal estimation (hybrid search)
  normal_max_nn: 30

features:
  seed: 5                   # codebooks (k-means), material patches and classifier
  workers: 2
  ransac_iterations: 300    # per primitive (cylinder, sphere, box planes)
  ransac_distance_m: 0.004  # inlier distance to a primitive's surface
  ransac_max_points: 3000   # primitives are fitted to a seeded subsample of this size
  histogram_bins: 11        # intensity and gradient histograms (thesis: 11)
  gradient_sigma_px: 1.0    # Gaussian derivative scale
  gradient_max: [0.25, 0.12, 0.08]  # upper bin edge of gradient orders 1, 2, 3 (intensity in [0, 1])
  felzenszwalb_scale: 100.0 # Alg. 4 patches (skimage.segmentation.felzenszwalb)
  felzenszwalb_sigma: 0.8
  felzenszwalb_min_size: 20
  fpfh_radii_m: [0.01, 0.03, 0.05]  # FPFH support radii (thesis: 1, 3, 5 cm)
  fpfh_max_nn: 100         # at most this many of the ball's voxel representatives (binds for under 5 %)
  fpfh_voxel_fraction: 0.25 # FPFH at radius r on the cloud voxelised at r x this (about 60 points in the ball)
  fpfh_words: 40            # k-means codebook size per radius
  hog_cell_px: 8
  hog_words: 33             # k-means codebook over HoG blocks; with the rest the vector has 234 columns
  codebook_samples: 20000   # descriptors sampled (seeded) to fit each codebook
  material:
    patches_per_material: 70  # rendered training patches per material, apart from the captures (40: 77 % on held-out patches)
    patch_px: 96
    sift_step_px: 6         # dense SIFT and colour-statistics grid
    sift_size_px: 12.0
    pca_components: 32      # SIFT and colour-statistics decorrelation (thesis, SIFT: 80)
    gmm_components: 16      # Fisher vector vocabulary (thesis: 256)
    sift_weight: 0.5        # SIFT's Fisher vector beside the colour one (held-out patches: 0 81 %, 0.25 81 %, 0.5 82 %, 1 82 %)
    svm_c: 1.0

affordances:
  seed: 13                  # splits and RLMCA's random initialisations
  workers: 2                # processes over (affordance, split); the output does not depend on it
  modes: [random, instance] # random 70/30 splits (thesis) and splits holding out whole object instances
  splits: 25                # train/test splits per affordance and mode (thesis: 25)
  test_size: 0.3
  cv_folds: 5               # cross-validation inside each training part (thesis: 5)
  k: 3                      # target neighbours and kNN neighbours (thesis: 3)
  n_components: 3           # d, the RLMCA projection dimension (thesis: 3)
  c_grid: [0.5, 2.0]        # impostor weight c, cross-validated
  lam_per_pair_grid: [0.03, 0.3]  # column penalty lambda per weighted target pair, cross-validated: lambda = value * k * sum_i w_i (a fold's fit and the final fit alike); [0.3, 3.0] until 2026-12-24 (README: held-out F1 0.550 -> 0.566)
  max_iter: 500             # final fit (with the smaller lambda 200 left 85 of 575 held-out finals unconverged, 500 leaves 1)
  max_iter_cv: 40           # cross-validation fits (cheaper, as the thesis's hinge-loss approximation)
  tol: 1.0e-4               # relative objective change that stops the proximal gradient
  pca_grid: [0, 2, 5, 10, 20]  # PCA dimensions tried for the kNN and SVM baselines (0 = no PCA)
  svm_c: 1.0

demonstrate:
  seed: 29                  # placements, noise and annotation slips of the simulated demonstrator
  workers: 2                # processes over captures; the output does not depend on it
  source: sim               # sim = the simulated demonstrator on segmented captures; file = recorded grasps
  file: data/external/demos.parquet  # source: file -- Parquet or CSV (schema in data/external/README.md)
  strict: true              # source: file -- false: an invalid row is skipped and its reason recorded
  counts: full              # full = every grasp labelled for every task; thesis = Table 0.11's (pos, neg) per task
  grasps_per_task: 2        # grasps placed for each task an object offers, per capture
  proposed_per_capture: 3   # grasps the robot proposes (grasp_planning.synthesis) annotated per capture
  attempts: 20              # tries per grasp before it is given up
  surface_samples: 4000     # points sampled on the true surface (placement, opening)
  depth_m: {low: 0.03, high: 0.05}    # box depth along the approach (finger reach)
  height_m: {low: 0.015, high: 0.035} # box height across the fingers (finger breadth)
  width_margin_m: 0.004     # opening beyond the surface on each side
  max_width_m: 0.08         # the gripper's opening (Franka Panda: 8 cm); wider placements are given up
  table_clearance_m: 0.003  # the box stays this far above the table
  pregrasp_m: 0.10          # the demonstrator knows the gripper: placements it cannot reach from 10 cm back are given up
  max_approach_z: 0.3       # the hand never comes from below: approach z at most this
  position_noise_m: 0.004   # a person's imprecision: centre jitter (per axis)
  approach_noise_deg: 8.0   # and approach jitter
  mislabel_rate: 0.03       # share of task labels flipped (annotation slips)
  rules:                    # what makes a grasp compatible with a task (holigrasp.grasping.rules)
    min_box_points: 20      # every task: observed points in the box
    part_share: 0.6         # HandleGrasp, LiftTop: share of the box on the handle / the removable top
    body_share: 0.7         # Squeeze, Pouring: share of the box on the body
    enclosure: 0.9          # Squeeze: share of the body between the finger planes inside the opening
    squeeze_middle: [0.15, 0.85]  # Squeeze: range of the body's main axis
    tool_far: 0.5           # Tool: position on the handle counted from the head's end
    handover_free: 0.7      # HandOver: share of the object's points outside the box
    handover_end: 0.3       # HandOver: within this of either end of the main axis
    pour_top_cos: 0.5       # Pouring: approach at most this towards the object's top (0.5 = 60 deg off its axis)
    pour_clear: 0.2         # Pouring: the top 20 % of the object's height stays clear of the box
    pickup_arm_m: 0.025     # PickUp: horizontal lever of the centre of mass about the closing axis
    pickup_top_share: 0.3   # PickUp, HandOver: at most this share of the box on a removable top
grasp_features:
  seed: 31                  # RANSAC subsamples of the grasp boxes
  workers: 2                # processes over captures; the output does not depend on it
  ransac_iterations: 50     # per primitive on a box's points (the object: features.ransac_iterations, 300)
  ransac_max_points: 300    # a box's points are subsampled (seeded) to at most this many (planning runs 500 boxes a query)
tasks:
  seed: 37                  # splits and RLMCA's random initialisations
  workers: 2                # processes over (task, split); the output does not depend on it
  modes: [random, instance, category]  # random 70/30 over grasps (thesis); holding out object instances; categories
  splits: 25                # train/test splits per task at random (thesis: 25)
  held_out_splits: 5        # splits per task holding out instances / categories (not in the thesis; 5 for time: splits 0-4 of 10 gave means within 0.01, std 0.02-0.04)
  test_size: 0.3
  cv_folds: 5               # cross-validation inside each training part (thesis: 5)
  k: 3                      # target neighbours and kNN neighbours (thesis: 3)
  n_components: 3           # d, the RLMCA projection dimension (thesis: 3)
  c_grid: [0.5, 2.0]        # impostor weight c, cross-validated
  lam_per_pair_grid: [0.5, 5.0]  # column penalty lambda per weighted target pair, cross-validated: lambda = value * k * sum_i w_i
  max_iter: 200             # final fit
  max_iter_cv: 20           # cross-validation fits (SpaRSA: about one evaluation per iteration)
  tol: 1.0e-4               # relative objective change that stops the proximal gradient
  pca_grid: [0, 2, 5, 10, 20]  # PCA dimensions tried for the kNN and SVM baselines (0 = no PCA)
  svm_c: 1.0
grasp_planning:
  seed: 41                  # synthesis planes, box sizes, the random baseline
  workers: 2                # processes over captures; the output does not depend on it
  tasks: null               # the tasks planned for (null = all seven of thesis Table 0.11)
  split: 0                  # the tasks stage's held-out-instance split: its test objects are planned for
  captures_per_object: 2    # views of each held-out object planned on
  top: 5                    # ranked grasps of ours executed per object and task (top-1 and top-5 figures)
  mcap_top: 50              # compatible grasps per task, ranked, written beside each capture (PoseArray)
  reach_margin_m: 0.005     # planned grasps clear the cloud and the table by this on approach (as transfer's)
  synthesis:                # thesis 5.g.3 (holigrasp.grasping.synthesis)
    grasps: 500             # M grasps per object
    slice_m: 0.003          # the slice: points this close to the plane
    width_margin_m: 0.005   # opening beyond the slice on each side
    max_width_m: 0.08       # the Panda hand's opening
    depth_m: {low: 0.03, high: 0.05}    # as the demonstrations' boxes
    height_m: {low: 0.015, high: 0.035}
    max_approach_z: 0.3     # never from below
    min_box_points: 20      # as demonstrate.rules.min_box_points
    max_rounds: 4           # up to 4 x M planes are tried
    slice_points: 1500      # planes and slices on a subsample of this many points
    table_clearance_m: 0.003  # boxes are raised this far above the table, as the demonstrator's
  sim:                      # grasp execution (holigrasp.sim.lift), VGN's lift test
    rate_hz: 240            # explicit steps: within ~10 % of the Coulomb limit (tests/test_lift.py)
    solver_iterations: 150
    settle_s: 0.2           # the rebuilt object settles before the hand comes
    pregrasp_m: 0.10        # approach from 10 cm back along the approach
    lift_m: 0.10            # lift 10 cm
    hold_s: 1.0             # hold 1 s after the lift (and after a task motion)
    success_rise_m: 0.08    # the object must have risen this much, both fingers touching it
    min_width_m: 0.002      # fingers closer than this: they closed on nothing
    pour_deg: 90.0          # Pouring: turn about the closing axis after the lift
    shake_m: 0.03           # shake: +-3 cm up and down ...
    shake_hz: 3.0           # ... at 3 Hz ...
    shake_s: 2.0            # ... for 2 s
    store_tilt_deg: 15.0    # store: set down and let go, the object must stand within this of upright
    hold_drift_m: 0.02      # after a motion the object must not have moved more than this in the hand
    object_mass_kg: 0.2     # as the captures' objects
    table_friction: 0.8
    pieces: 8               # convex pieces of a non-convex part (handles, hooks, cups)
    grip_force_n: 20.0      # per finger (Panda: 70 N continuous for the hand)
    finger_friction: 1.0    # pads; combined with the object's 0.8 by pybullet (product)
    hand_mass_kg: 0.7
    finger_mass_kg: 0.05
    speed_m_s: 0.1          # hand speed on approach and lift
    constraint_force_n: 300.0  # how hard the floating hand is held to its path
prototypes:
  seed: 43                  # which grasps and objects, box subsamples, the clusterings' starts
  workers: 2                # processes over lift tests; the output does not depend on it
  test_size: 0.3            # share of objects held out: the prototypes are fitted to them and executed
  demo_sample: 600          # demonstrations lift-tested here; those that hold join the planner's held grasps
  max_grasps: 500           # grasps clustered (a seeded sample of the held ones)
  box_points: 64            # points of a box cloud (seeded subsample)
  sigma_m: 0.005            # the KDE's kernel width (eq. 45)
  grid_spacing_m: 0.004     # the grid eq. 45 is integrated on (at most sigma_m)
  rotations: 8              # eq. 46: turns about the approach ...
  translations_m: [-0.01, 0.0, 0.01]  # ... times shifts along it: l = 24 poses
  power: 2.0                # p of eq. 46
  sigma_k: 0.1              # sigma_K of the RBF K = exp(-d / sigma_K)
  clusters: [3, 5]          # cluster counts (thesis figs 0.29-0.30)
  kpca_components: 10       # kernel PCA dimensions of the Detry route
  cgplvm:                   # the CGPLVM route (thesis 5.c.3)
    dims: 20                # the Gram matrix projected to 20 dimensions
    inducing_per_cluster: 3
    beta: 1.0               # prior precision of eq. 38
    n_restarts: 2
    max_iter: 300
  candidates: 200           # synthesized poses each prototype is fitted at on a held-out object
transfer:
  seed: 47                  # the demonstrator's scatter, candidate poses, the Monte-Carlo samples
  workers: 2                # processes over captures; the output does not depend on it
  thesis_cells:             # Table 0.44's "Dem." cells, by catalogue category (fig. 0.43's objects)
    potato_box: [store]
    cuboid_shaker: [store, pour, shake]
    salt_shaker: [shake]
    cleaning_spray: [pour]
  templates: [bottle, cuboid, vessel]  # categories of these templates with a main axis join the full matrix
  min_axis_ratio: 1.1       # a main axis: first principal spread of the cloud >= 1.1 x the second (potato box: 1.2)
  upright_deg: 10.0         # standing: the main axis within 10 deg of vertical
  captures_per_category: 2  # standing captures of each category demonstrated on and transferred to
  position_noise: 0.02      # the person's scatter of the relative grasp position (sd)
  teleop_position_noise_m: 0.002  # the thesis teleoperated the gripper: placement jitter (per axis) ...
  teleop_approach_noise_deg: 3.0  # ... and approach jitter, smaller than a hand demonstration's
  prototype_method: detry   # the prototypes stage's gripper prototypes used (detry or cgplvm) ...
  prototype_clusters: 5     # ... and how many
  sigma_m: 0.005            # surface densities (eq. 54): isotropic Gaussian on position, m
  kappa: 10.0               # ... and two antipodal von Mises-Fisher kernels on the normal
  samples: 2000             # M of eq. 58: Monte-Carlo samples from the object's density
  candidates: 600           # poses (synthesized grasp frames) the constraints are evaluated at (thesis-cell MAE 6.7 at 300, 5.6 at 600)
  reach_margin_m: 0.005     # the hand's swept volume grown by 5 mm in the reach check (the cloud misses the back)
  prune: 1.0e-3             # f_t below 0.1 % of its largest value: the pose is discarded before f_g (5.k.3)
  image_width: 320          # fig. 0.45's renders from the capture's camera, pixels

uci:
  seed: 17                  # splits, the class kept in the one-vs-rest check, initial transforms
  workers: 2                # processes over (dataset, split); the output does not depend on it
  datasets: [iris, wine, vowel, balance]  # Tables 0.1-0.4 of the thesis
  splits: 50                # random stratified 70/30 splits per dataset (thesis: 50)
  test_size: 0.3
  cv_folds: 3               # cross-validation inside each training part (thesis: 3)
  k: 3                      # target neighbours and kNN neighbours (thesis: 3)
  c_grid: [0.5, 2.0]        # impostor weight c, cross-validated for LMCA and LMCA-OD (RLMCA uses LMCA's)
  dim_fractions: [0.25, 0.5, 0.75, 1.0]  # projection dimensions ceil(f * D) tried for LMCA and RLMCA
  lam_per_pair_grid: [0.3, 1.0, 3.0]     # RLMCA lambda per weighted target pair: lambda = value * k * sum_i w_i
  mu: 0.5                   # LMNN impostor weight (thesis Alg. 1)
  max_iter: 300             # final fits (LMNN: 5x)
  max_iter_cv: 40           # cross-validation fits
  tol: 1.0e-5               # LMCA gradient / RLMCA relative-objective tolerance
  zero_tol: 1.0e-3          # a column of L is zero below this fraction of the largest column norm

similarity:
  mode: random              # which split mode's learned transforms are analysed
  covariance: ledoit_wolf   # shrinkage of the magnitude covariance (25 samples in 234 dimensions): ledoit_wolf | oas
  neighbours: 3             # nearest affordances by KL divergence (thesis Table 0.10: 3)
  painted_per_affordance: 3 # positive captures painted by feature importance (eq. 44)
  seed: 5                   # which positive captures are painted

uci_clustering:
  seed: 23                  # splits and the models' random starts
  workers: 2                # processes over (dataset, experiment, split); the output does not depend on it
  datasets: [iris, wine, vowel, balance]  # Tables 0.7-0.8; Olivetti, UMist, Gesture are not available offline
  splits: 10                # random stratified splits per dataset and experiment (thesis: 10)
  dataset_splits: {}        # per-dataset exceptions to splits, e.g. {vowel: 5}; none since the GP-LVM code is numba
                            # (the stage with all four at 10 splits: 4.2 minutes, 2026-12-22; README)
  cv_folds: 5               # cross-validation in the labelled 30/70 experiment (thesis: 5)
  unlabelled_cv_folds: 5    # the unlabelled 70/30 experiment's selection by CHI / AIC (thesis: 5; 1 = one fit on the training part)
  standardise_grid: [false, true]  # preprocessing: none or standardisation (Table 0.5); the GP-LVMs' too in the labelled experiment
  pca_grid: [0, 2, 5, 10, 20]   # baseline PPCA dimensions for the latent >= 2 setting (0 = none, below D only)
  latent_grid: [2, 3]         # GP-LVM / CGPLVM latent dimensions for the latent >= 2 setting
  inducing_per_cluster: [1]  # inducing points M = value x number of clusters; 1 (no merging) lifts Wine from 0.54 to 0.80 and beats 2 and 4 on both; 8 did better on Iris only (BENCHMARKS.md, the GP-LVM gap)
  beta_grid: [1.0, 10.0, 100.0]  # CGPLVM prior precision beta (eq. 38); GP-LVM is beta = 0. 100 joined with the correlation prior
  prior: correlation        # what eq. 38 sums over K_MM's off-diagonal: covariance (the thesis's formula, scales with the
                            # data's units) or correlation (k / s², unit-free); correlation with beta up to 100 lifted labelled
                            # Iris 0.659 -> 0.726 and Vowel 0.374 -> 0.402, covariance with the same grid did not (README)
  ap_damping: [0.5, 0.75, 0.97]      # Affinity Propagation damping (Table 0.5: 0.5-0.97)
  birch_threshold: [0.1, 0.5, 1.0, 5.0]  # Birch threshold (Table 0.5: 0.1-5)
  meanshift_quantile: [0.05, 0.2, 0.5]  # Mean Shift bandwidth quantile (Table 0.5: 0.001-0.98)
  n_restarts: 2             # GP-LVM fits from different inducing-point draws; the best bound is kept
  max_iter: 300             # L-BFGS iterations per restart

report:
  contact_sheet_captures: 12  # captures shown side by side (RGB | depth) in the report
  painted_captures: 6         # captures whose points are painted by feature words
  seed: 7                     # which captures the report samples
  workers: 2                  # processes drawing the sections (matplotlib); the report does not depend on it

parallel:                   # where the stages' fan-outs run; outputs do not depend on it (no stage tracks it)
  scheduler: null           # null: local processes; local: a Dask LocalCluster; or tcp://host:8786

retrain:                    # the Prefect flow pipelines/retrain.py (make serve)
  inbox: data/inbox         # new *.mcap recordings (named in an inbox labels.yaml) and demonstration files
  quarantine: data/quarantine  # rejected files, each with <name>.reason.txt
  settle_s: 10              # a file is taken only once unchanged this long (a copy in progress waits)
  history: data/retrain/history.json  # successful runs: flow run, experiment name, time
  cron: "0 2 * * *"         # the deployment's schedule: nightly at 02:00
  timezone: UTC
