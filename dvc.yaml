# The holigrasp pipeline. Every path a stage reads or writes is passed on its command line.
stages:
  render:
    cmd: >-
      python stages/render.py --params params.yaml
      --catalogue src/holigrasp/catalogue/objects.yaml
      --objects data/raw/objects.parquet --captures data/raw/captures.parquet
      --mcap-dir data/raw/captures --metrics data/metrics/render.json --no-progress
    deps:
      - stages/_common.py
      - stages/render.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/io
      - src/holigrasp/parallel.py
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/render.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/capture.py
      - src/holigrasp/sim/dataset.py
      - src/holigrasp/sim/scene.py
      - src/holigrasp/sim/sensor.py
      - data/external
    params:
      - render
    outs:
      - data/raw/objects.parquet
      - data/raw/captures.parquet
      - data/raw/captures
    metrics:
      - data/metrics/render.json:
          cache: false

  segment:
    cmd: >-
      python stages/segment.py --params params.yaml --captures data/raw/captures.parquet
      --clouds data/interim/clouds --quality data/interim/segment_quality.parquet
      --metrics data/metrics/segment.json --no-progress
    deps:
      - stages/_common.py
      - stages/segment.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue/__init__.py
      - src/holigrasp/catalogue/catalogue.py
      - src/holigrasp/catalogue/shapes.py
      - src/holigrasp/errors.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/capture_index.py
      - src/holigrasp/io/mcap_capture.py
      - src/holigrasp/io/ros2.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/io/distortion.py
      - src/holigrasp/io/recordings.py
      - src/holigrasp/parallel.py
      - src/holigrasp/perception
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/segment.py
      - src/holigrasp/seeding.py
      - data/raw/captures.parquet
      - data/raw/captures
    params:
      - segment
    outs:
      - data/interim/clouds
      - data/interim/segment_quality.parquet
    metrics:
      - data/metrics/segment.json:
          cache: false

  features:
    cmd: >-
      python stages/features.py --params params.yaml
      --catalogue src/holigrasp/catalogue/objects.yaml
      --objects data/raw/objects.parquet --captures data/raw/captures.parquet
      --clouds data/interim/clouds --quality data/interim/segment_quality.parquet
      --features data/features/objects.parquet --point-words data/features/point_words.parquet
      --models data/models/features --metrics data/metrics/features.json --no-progress
    deps:
      - stages/_common.py
      - stages/features.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/features/__init__.py
      - src/holigrasp/features/codebook.py
      - src/holigrasp/features/colour.py
      - src/holigrasp/features/gradients.py
      - src/holigrasp/features/hog.py
      - src/holigrasp/features/image_region.py
      - src/holigrasp/features/material.py
      - src/holigrasp/features/shape.py
      - src/holigrasp/features/stack.py
      - src/holigrasp/features/surface.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/capture_index.py
      - src/holigrasp/io/mcap_capture.py
      - src/holigrasp/io/ros2.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/io/distortion.py
      - src/holigrasp/io/recordings.py
      - src/holigrasp/parallel.py
      - src/holigrasp/perception
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/features.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/segment.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/scene.py
      - data/raw/objects.parquet
      - data/raw/captures.parquet
      - data/raw/captures
      - data/interim/clouds
      - data/interim/segment_quality.parquet
    params:
      - features
    outs:
      - data/features/objects.parquet
      - data/features/point_words.parquet
      - data/models/features
    metrics:
      - data/metrics/features.json:
          cache: false

  affordances:
    cmd: >-
      python stages/affordances.py --params params.yaml
      --features data/features/objects.parquet --objects data/raw/objects.parquet
      --results data/affordances/results.parquet --transforms data/models/affordances/transforms.npz
      --metrics data/metrics/affordances.json --no-progress
    deps:
      - stages/_common.py
      - stages/_protocol.py
      - stages/affordances.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/evaluation/__init__.py
      - src/holigrasp/evaluation/knn.py
      - src/holigrasp/evaluation/linear_svm.py
      - src/holigrasp/evaluation/protocol.py
      - src/holigrasp/features/__init__.py
      - src/holigrasp/features/codebook.py
      - src/holigrasp/features/colour.py
      - src/holigrasp/features/gradients.py
      - src/holigrasp/features/hog.py
      - src/holigrasp/features/image_region.py
      - src/holigrasp/features/material.py
      - src/holigrasp/features/shape.py
      - src/holigrasp/features/stack.py
      - src/holigrasp/features/surface.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/lbfgsb.py
      - src/holigrasp/numba_cache.py
      - src/holigrasp/metric/__init__.py
      - src/holigrasp/metric/kernels.py
      - src/holigrasp/metric/lmnn.py
      - src/holigrasp/metric/rlmca.py
      - src/holigrasp/metric/rlmca_prox.py
      - src/holigrasp/numpy_exact.py
      - src/holigrasp/parallel.py
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/features.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/protocol.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/scene.py
      - data/features/objects.parquet
      - data/raw/objects.parquet
    params:
      - affordances
    outs:
      - data/affordances/results.parquet
      - data/models/affordances/transforms.npz
    metrics:
      - data/metrics/affordances.json:
          cache: false

  demonstrate:
    cmd: >-
      python stages/demonstrate.py --params params.yaml --captures data/raw/captures.parquet
      --objects data/raw/objects.parquet --clouds data/interim/clouds --quality data/interim/segment_quality.parquet
      --demos data/raw/demos.parquet --metrics data/metrics/demonstrate.json --no-progress
    deps:
      - stages/_common.py
      - stages/demonstrate.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/grasping/__init__.py
      - src/holigrasp/grasping/demonstrator.py
      - src/holigrasp/grasping/demos.py
      - src/holigrasp/grasping/feasibility.py
      - src/holigrasp/grasping/grasps.py
      - src/holigrasp/grasping/objects.py
      - src/holigrasp/grasping/rules.py
      - src/holigrasp/grasping/synthesis.py
      - src/holigrasp/grasping/tasks.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/capture_index.py
      - src/holigrasp/io/mcap_capture.py
      - src/holigrasp/io/ros2.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/io/distortion.py
      - src/holigrasp/io/recordings.py
      - src/holigrasp/parallel.py
      - src/holigrasp/perception
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/demonstrate.py
      - src/holigrasp/schema/grasp_planning.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/segment.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/gripper.py
      - src/holigrasp/sim/scene.py
      - data/raw/captures.parquet
      - data/raw/captures
      - data/raw/objects.parquet
      - data/interim/clouds
      - data/interim/segment_quality.parquet
      - data/external
    params:
      - demonstrate
      - grasp_planning.synthesis
      - grasp_planning.sim.pregrasp_m
    outs:
      - data/raw/demos.parquet
    metrics:
      - data/metrics/demonstrate.json:
          cache: false

  grasp_features:
    cmd: >-
      python stages/grasp_features.py --params params.yaml --demos data/raw/demos.parquet
      --captures data/raw/captures.parquet --clouds data/interim/clouds
      --object-features data/features/objects.parquet --point-words data/features/point_words.parquet
      --codebooks data/models/features/codebooks.npz --features data/features/grasps.parquet
      --metrics data/metrics/grasp_features.json --no-progress
    deps:
      - stages/_common.py
      - stages/grasp_features.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/features
      - src/holigrasp/grasping/__init__.py
      - src/holigrasp/grasping/demos.py
      - src/holigrasp/grasping/grasps.py
      - src/holigrasp/grasping/objects.py
      - src/holigrasp/grasping/tasks.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/capture_index.py
      - src/holigrasp/io/mcap_capture.py
      - src/holigrasp/io/ros2.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/io/distortion.py
      - src/holigrasp/io/recordings.py
      - src/holigrasp/parallel.py
      - src/holigrasp/perception
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/features.py
      - src/holigrasp/schema/grasp_features.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/segment.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/scene.py
      - data/raw/demos.parquet
      - data/raw/captures.parquet
      - data/raw/captures
      - data/interim/clouds
      - data/features/objects.parquet
      - data/features/point_words.parquet
      - data/models/features
    params:
      - features
      - grasp_features
    outs:
      - data/features/grasps.parquet
    metrics:
      - data/metrics/grasp_features.json:
          cache: false

  tasks:
    cmd: >-
      python stages/tasks.py --params params.yaml --features data/features/grasps.parquet
      --demos data/raw/demos.parquet --results data/tasks/results.parquet
      --transforms data/models/tasks/transforms.npz --metrics data/metrics/tasks.json --no-progress
    deps:
      - stages/_common.py
      - stages/_protocol.py
      - stages/tasks.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/evaluation/__init__.py
      - src/holigrasp/evaluation/knn.py
      - src/holigrasp/evaluation/linear_svm.py
      - src/holigrasp/evaluation/protocol.py
      - src/holigrasp/features/__init__.py
      - src/holigrasp/features/codebook.py
      - src/holigrasp/features/colour.py
      - src/holigrasp/features/gradients.py
      - src/holigrasp/features/hog.py
      - src/holigrasp/features/image_region.py
      - src/holigrasp/features/material.py
      - src/holigrasp/features/shape.py
      - src/holigrasp/features/stack.py
      - src/holigrasp/features/surface.py
      - src/holigrasp/grasping/__init__.py
      - src/holigrasp/grasping/tasks.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/lbfgsb.py
      - src/holigrasp/numba_cache.py
      - src/holigrasp/metric/__init__.py
      - src/holigrasp/metric/kernels.py
      - src/holigrasp/metric/lmnn.py
      - src/holigrasp/metric/rlmca.py
      - src/holigrasp/metric/rlmca_prox.py
      - src/holigrasp/numpy_exact.py
      - src/holigrasp/parallel.py
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/features.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/protocol.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/scene.py
      - data/features/grasps.parquet
      - data/raw/demos.parquet
    params:
      - tasks
    outs:
      - data/tasks/results.parquet
      - data/models/tasks/transforms.npz
    metrics:
      - data/metrics/tasks.json:
          cache: false

  grasp_planning:
    cmd: >-
      python stages/grasp_planning.py --params params.yaml --captures data/raw/captures.parquet
      --objects data/raw/objects.parquet --clouds data/interim/clouds --object-features data/features/objects.parquet
      --point-words data/features/point_words.parquet --codebooks data/models/features/codebooks.npz
      --grasp-features data/features/grasps.parquet --demos data/raw/demos.parquet
      --transforms data/models/tasks/transforms.npz --planned data/grasps/planned.parquet
      --mcap-dir data/grasps/planned --models data/models/grasping --lift-frames data/grasps/lift_frames.mcap
      --metrics data/metrics/grasp_planning.json --no-progress
    deps:
      - stages/_common.py
      - stages/grasp_planning.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/evaluation/__init__.py
      - src/holigrasp/evaluation/knn.py
      - src/holigrasp/evaluation/linear_svm.py
      - src/holigrasp/evaluation/protocol.py
      - src/holigrasp/features
      - src/holigrasp/grasping/__init__.py
      - src/holigrasp/grasping/baselines.py
      - src/holigrasp/grasping/demos.py
      - src/holigrasp/grasping/execution.py
      - src/holigrasp/grasping/feasibility.py
      - src/holigrasp/grasping/grasps.py
      - src/holigrasp/grasping/objects.py
      - src/holigrasp/grasping/planner.py
      - src/holigrasp/grasping/rules.py
      - src/holigrasp/grasping/synthesis.py
      - src/holigrasp/grasping/tasks.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/capture_index.py
      - src/holigrasp/io/mcap_capture.py
      - src/holigrasp/io/ros2.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/io/distortion.py
      - src/holigrasp/io/recordings.py
      - src/holigrasp/lbfgsb.py
      - src/holigrasp/numba_cache.py
      - src/holigrasp/metric/__init__.py
      - src/holigrasp/metric/kernels.py
      - src/holigrasp/metric/lmnn.py
      - src/holigrasp/metric/rlmca.py
      - src/holigrasp/metric/rlmca_prox.py
      - src/holigrasp/numpy_exact.py
      - src/holigrasp/parallel.py
      - src/holigrasp/perception
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/demonstrate.py
      - src/holigrasp/schema/features.py
      - src/holigrasp/schema/grasp_features.py
      - src/holigrasp/schema/grasp_planning.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/protocol.py
      - src/holigrasp/schema/segment.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/collision.py
      - src/holigrasp/sim/grasp_world.py
      - src/holigrasp/sim/gripper.py
      - src/holigrasp/sim/lift.py
      - src/holigrasp/sim/scene.py
      - data/raw/captures.parquet
      - data/raw/captures
      - data/raw/objects.parquet
      - data/interim/clouds
      - data/features/objects.parquet
      - data/features/point_words.parquet
      - data/models/features
      - data/features/grasps.parquet
      - data/raw/demos.parquet
      - data/models/tasks/transforms.npz
    params:
      - grasp_planning
      - tasks
      - features
      - grasp_features
      - demonstrate
    outs:
      - data/grasps/planned.parquet
      - data/grasps/planned
      - data/grasps/lift_frames.mcap
      - data/models/grasping
    metrics:
      - data/metrics/grasp_planning.json:
          cache: false

  prototypes:
    cmd: >-
      python stages/prototypes.py --params params.yaml --captures data/raw/captures.parquet
      --objects data/raw/objects.parquet --clouds data/interim/clouds --demos data/raw/demos.parquet
      --planned data/grasps/planned.parquet --prototypes data/prototypes/prototypes.parquet
      --latent data/prototypes/latent.parquet --fitted data/prototypes/fitted.parquet
      --metrics data/metrics/prototypes.json --no-progress
    deps:
      - stages/_common.py
      - stages/prototypes.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/gplvm/__init__.py
      - src/holigrasp/gplvm/bound.py
      - src/holigrasp/gplvm/cgplvm.py
      - src/holigrasp/gplvm/predictive.py
      - src/holigrasp/grasping/__init__.py
      - src/holigrasp/grasping/baselines.py
      - src/holigrasp/grasping/demos.py
      - src/holigrasp/grasping/execution.py
      - src/holigrasp/grasping/feasibility.py
      - src/holigrasp/grasping/grasps.py
      - src/holigrasp/grasping/objects.py
      - src/holigrasp/grasping/prototypes.py
      - src/holigrasp/grasping/synthesis.py
      - src/holigrasp/grasping/tasks.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/capture_index.py
      - src/holigrasp/io/mcap_capture.py
      - src/holigrasp/io/ros2.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/io/distortion.py
      - src/holigrasp/io/recordings.py
      - src/holigrasp/evaluation/__init__.py
      - src/holigrasp/evaluation/ami.py
      - src/holigrasp/lbfgsb.py
      - src/holigrasp/numba_cache.py
      - src/holigrasp/parallel.py
      - src/holigrasp/perception
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/grasp_planning.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/prototypes.py
      - src/holigrasp/schema/segment.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/collision.py
      - src/holigrasp/sim/grasp_world.py
      - src/holigrasp/sim/gripper.py
      - src/holigrasp/sim/lift.py
      - src/holigrasp/sim/scene.py
      - data/raw/captures.parquet
      - data/raw/captures
      - data/raw/objects.parquet
      - data/interim/clouds
      - data/raw/demos.parquet
      - data/grasps/planned.parquet
    params:
      - prototypes
      - grasp_planning.synthesis
      - grasp_planning.sim
    outs:
      - data/prototypes/prototypes.parquet
      - data/prototypes/latent.parquet
      - data/prototypes/fitted.parquet
    metrics:
      - data/metrics/prototypes.json:
          cache: false

  transfer:
    cmd: >-
      python stages/transfer.py --params params.yaml --captures data/raw/captures.parquet
      --objects data/raw/objects.parquet --clouds data/interim/clouds
      --prototypes data/prototypes/prototypes.parquet --results data/transfer/results.parquet
      --frames data/transfer/frames.mcap --metrics data/metrics/transfer.json --no-progress
    deps:
      - stages/_common.py
      - stages/transfer.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/grasping/__init__.py
      - src/holigrasp/grasping/axis_demonstrator.py
      - src/holigrasp/grasping/demonstrator.py
      - src/holigrasp/grasping/demos.py
      - src/holigrasp/grasping/execution.py
      - src/holigrasp/grasping/feasibility.py
      - src/holigrasp/grasping/grasps.py
      - src/holigrasp/grasping/objects.py
      - src/holigrasp/grasping/rules.py
      - src/holigrasp/grasping/synthesis.py
      - src/holigrasp/grasping/tasks.py
      - src/holigrasp/grasping/transfer.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/capture_index.py
      - src/holigrasp/io/mcap_capture.py
      - src/holigrasp/io/ros2.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/io/distortion.py
      - src/holigrasp/io/recordings.py
      - src/holigrasp/parallel.py
      - src/holigrasp/perception
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/demonstrate.py
      - src/holigrasp/schema/grasp_planning.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/segment.py
      - src/holigrasp/schema/transfer.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/collision.py
      - src/holigrasp/sim/grasp_world.py
      - src/holigrasp/sim/gripper.py
      - src/holigrasp/sim/lift.py
      - src/holigrasp/sim/scene.py
      - data/raw/captures.parquet
      - data/raw/captures
      - data/raw/objects.parquet
      - data/interim/clouds
      - data/prototypes/prototypes.parquet
    params:
      - transfer
      - demonstrate
      - grasp_planning.synthesis
      - grasp_planning.sim
    outs:
      - data/transfer/results.parquet
      - data/transfer/frames.mcap
    metrics:
      - data/metrics/transfer.json:
          cache: false

  uci_metric:
    cmd: >-
      python stages/uci_metric.py --params params.yaml
      --results data/uci/results.parquet
      --metrics data/metrics/uci_metric.json --balancing data/metrics/uci_balancing.json --no-progress
    deps:
      - stages/_common.py
      - stages/uci_metric.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/datasets
      - src/holigrasp/errors.py
      - src/holigrasp/evaluation/__init__.py
      - src/holigrasp/evaluation/knn.py
      - src/holigrasp/evaluation/linear_svm.py
      - src/holigrasp/evaluation/protocol.py
      - src/holigrasp/evaluation/uci_protocol.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/lbfgsb.py
      - src/holigrasp/numba_cache.py
      - src/holigrasp/metric/__init__.py
      - src/holigrasp/metric/kernels.py
      - src/holigrasp/metric/lmnn.py
      - src/holigrasp/metric/rlmca.py
      - src/holigrasp/metric/rlmca_prox.py
      - src/holigrasp/numpy_exact.py
      - src/holigrasp/parallel.py
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/uci_metric.py
      - src/holigrasp/seeding.py
    params:
      - uci
    outs:
      - data/uci/results.parquet
    metrics:
      - data/metrics/uci_metric.json:
          cache: false
      - data/metrics/uci_balancing.json:
          cache: false

  similarity:
    cmd: >-
      python stages/similarity.py --params params.yaml --kind affordance
      --transforms data/models/affordances/transforms.npz --features data/features/objects.parquet
      --labels data/raw/objects.parquet --point-words data/features/point_words.parquet
      --kl data/similarity/affordance_kl.parquet --neighbours data/similarity/affordance_neighbours.parquet --variants data/similarity/affordance_neighbour_variants.parquet
      --importance data/similarity/affordance_importance.parquet --weights data/similarity/affordance_weights.parquet
      --painted data/similarity/affordance_painted.parquet --metrics data/metrics/similarity.json
    deps:
      - stages/_common.py
      - stages/similarity.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/features/__init__.py
      - src/holigrasp/features/codebook.py
      - src/holigrasp/features/colour.py
      - src/holigrasp/features/gradients.py
      - src/holigrasp/features/hog.py
      - src/holigrasp/features/image_region.py
      - src/holigrasp/features/material.py
      - src/holigrasp/features/shape.py
      - src/holigrasp/features/stack.py
      - src/holigrasp/features/surface.py
      - src/holigrasp/grasping/__init__.py
      - src/holigrasp/grasping/tasks.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/parallel.py
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/features.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/similarity.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/scene.py
      - src/holigrasp/similarity
      - data/models/affordances/transforms.npz
      - data/features/objects.parquet
      - data/features/point_words.parquet
      - data/raw/objects.parquet
    params:
      - similarity
    outs:
      - data/similarity/affordance_kl.parquet
      - data/similarity/affordance_neighbours.parquet
      - data/similarity/affordance_neighbour_variants.parquet
      - data/similarity/affordance_importance.parquet
      - data/similarity/affordance_weights.parquet
      - data/similarity/affordance_painted.parquet
    metrics:
      - data/metrics/similarity.json:
          cache: false

  task_similarity:
    cmd: >-
      python stages/similarity.py --params params.yaml --kind task
      --transforms data/models/tasks/transforms.npz --features data/features/grasps.parquet
      --labels data/raw/demos.parquet --point-words data/features/point_words.parquet
      --kl data/similarity/task_kl.parquet --neighbours data/similarity/task_neighbours.parquet --variants data/similarity/task_neighbour_variants.parquet
      --importance data/similarity/task_importance.parquet --weights data/similarity/task_weights.parquet
      --painted data/similarity/task_painted.parquet --metrics data/metrics/task_similarity.json
    deps:
      - stages/_common.py
      - stages/similarity.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/errors.py
      - src/holigrasp/features/__init__.py
      - src/holigrasp/features/codebook.py
      - src/holigrasp/features/colour.py
      - src/holigrasp/features/gradients.py
      - src/holigrasp/features/hog.py
      - src/holigrasp/features/image_region.py
      - src/holigrasp/features/material.py
      - src/holigrasp/features/shape.py
      - src/holigrasp/features/stack.py
      - src/holigrasp/features/surface.py
      - src/holigrasp/grasping/__init__.py
      - src/holigrasp/grasping/tasks.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/parallel.py
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/features.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/similarity.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/scene.py
      - src/holigrasp/similarity
      - data/models/tasks/transforms.npz
      - data/features/grasps.parquet
      - data/features/point_words.parquet
      - data/raw/demos.parquet
    params:
      - similarity
    outs:
      - data/similarity/task_kl.parquet
      - data/similarity/task_neighbours.parquet
      - data/similarity/task_neighbour_variants.parquet
      - data/similarity/task_importance.parquet
      - data/similarity/task_weights.parquet
      - data/similarity/task_painted.parquet
    metrics:
      - data/metrics/task_similarity.json:
          cache: false

  uci_clustering:
    cmd: >-
      python stages/uci_clustering.py --params params.yaml
      --results data/uci_clustering/results.parquet --latent data/uci_clustering/latent.parquet
      --metrics data/metrics/uci_clustering.json --no-progress
    deps:
      - stages/_common.py
      - stages/uci_clustering.py
      - src/holigrasp/__init__.py
      - src/holigrasp/datasets
      - src/holigrasp/errors.py
      - src/holigrasp/evaluation/__init__.py
      - src/holigrasp/evaluation/mean_shift.py
      - src/holigrasp/evaluation/affinity_propagation.py
      - src/holigrasp/gplvm
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/evaluation/ami.py
      - src/holigrasp/lbfgsb.py
      - src/holigrasp/numba_cache.py
      - src/holigrasp/parallel.py
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/uci_clustering.py
      - src/holigrasp/seeding.py
    params:
      - uci_clustering
    outs:
      - data/uci_clustering/results.parquet
      - data/uci_clustering/latent.parquet
    metrics:
      - data/metrics/uci_clustering.json:
          cache: false

  report:
    cmd: >-
      python stages/report.py --params params.yaml
      --objects data/raw/objects.parquet --captures data/raw/captures.parquet
      --quality data/interim/segment_quality.parquet --clouds data/interim/clouds
      --features data/features/objects.parquet --point-words data/features/point_words.parquet
      --features-metrics data/metrics/features.json
      --affordance-results data/affordances/results.parquet --uci-results data/uci/results.parquet
      --similarity data/similarity --similarity-metrics data/metrics/similarity.json
      --demos data/raw/demos.parquet --demonstrate-metrics data/metrics/demonstrate.json
      --task-results data/tasks/results.parquet --task-similarity-metrics data/metrics/task_similarity.json
      --planned data/grasps/planned.parquet --planned-mcap data/grasps/planned --lift-frames data/grasps/lift_frames.mcap
      --planning-metrics data/metrics/grasp_planning.json
      --prototypes data/prototypes/prototypes.parquet --prototype-latent data/prototypes/latent.parquet
      --prototypes-metrics data/metrics/prototypes.json
      --transfer-results data/transfer/results.parquet --transfer-frames data/transfer/frames.mcap
      --transfer-metrics data/metrics/transfer.json
      --clustering-results data/uci_clustering/results.parquet --clustering-latent data/uci_clustering/latent.parquet
      --changes data/retrain/changes.json
      --html reports/index.html --markdown reports/report.md --figures reports/figures
    deps:
      - stages/_common.py
      - stages/report.py
      - src/holigrasp/__init__.py
      - src/holigrasp/affordances.py
      - src/holigrasp/camera.py
      - src/holigrasp/catalogue
      - src/holigrasp/datasets
      - src/holigrasp/errors.py
      - src/holigrasp/evaluation
      - src/holigrasp/features/__init__.py
      - src/holigrasp/features/codebook.py
      - src/holigrasp/features/colour.py
      - src/holigrasp/features/gradients.py
      - src/holigrasp/features/hog.py
      - src/holigrasp/features/image_region.py
      - src/holigrasp/features/material.py
      - src/holigrasp/features/shape.py
      - src/holigrasp/features/stack.py
      - src/holigrasp/features/surface.py
      - src/holigrasp/gplvm/__init__.py
      - src/holigrasp/gplvm/bound.py
      - src/holigrasp/gplvm/cgplvm.py
      - src/holigrasp/gplvm/predictive.py
      - src/holigrasp/gplvm/protocol.py
      - src/holigrasp/grasping/__init__.py
      - src/holigrasp/grasping/axis_demonstrator.py
      - src/holigrasp/grasping/demonstrator.py
      - src/holigrasp/grasping/demos.py
      - src/holigrasp/grasping/feasibility.py
      - src/holigrasp/grasping/grasps.py
      - src/holigrasp/grasping/objects.py
      - src/holigrasp/grasping/rules.py
      - src/holigrasp/grasping/synthesis.py
      - src/holigrasp/grasping/tasks.py
      - src/holigrasp/grasping/transfer.py
      - src/holigrasp/inliers.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/io/capture_index.py
      - src/holigrasp/io/mcap_capture.py
      - src/holigrasp/io/ros2.py
      - src/holigrasp/io/schemas.py
      - src/holigrasp/io/tables.py
      - src/holigrasp/io/distortion.py
      - src/holigrasp/io/recordings.py
      - src/holigrasp/lbfgsb.py
      - src/holigrasp/numba_cache.py
      - src/holigrasp/metric/__init__.py
      - src/holigrasp/metric/kernels.py
      - src/holigrasp/metric/lmnn.py
      - src/holigrasp/metric/rlmca.py
      - src/holigrasp/metric/rlmca_prox.py
      - src/holigrasp/numpy_exact.py
      - src/holigrasp/parallel.py
      - src/holigrasp/perception
      - src/holigrasp/report
      - src/holigrasp/retraining/__init__.py
      - src/holigrasp/retraining/publish.py
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/demonstrate.py
      - src/holigrasp/schema/features.py
      - src/holigrasp/schema/grasp_planning.py
      - src/holigrasp/schema/parallel.py
      - src/holigrasp/schema/report.py
      - src/holigrasp/schema/segment.py
      - src/holigrasp/seeding.py
      - src/holigrasp/sim/__init__.py
      - src/holigrasp/sim/gripper.py
      - src/holigrasp/sim/scene.py
      - src/holigrasp/similarity/__init__.py
      - src/holigrasp/similarity/gaussian.py
      - src/holigrasp/similarity/neighbours.py
      - src/holigrasp/similarity/painting.py
      - data/raw/objects.parquet
      - data/raw/captures.parquet
      - data/raw/captures
      - data/interim/segment_quality.parquet
      - data/interim/clouds
      - data/features/objects.parquet
      - data/features/point_words.parquet
      - data/metrics/features.json
      - data/affordances/results.parquet
      - data/uci/results.parquet
      - data/similarity/affordance_kl.parquet
      - data/similarity/affordance_neighbours.parquet
      - data/similarity/affordance_neighbour_variants.parquet
      - data/similarity/affordance_importance.parquet
      - data/similarity/affordance_painted.parquet
      - data/metrics/similarity.json
      - data/uci_clustering/results.parquet
      - data/uci_clustering/latent.parquet
      - data/raw/demos.parquet
      - data/metrics/demonstrate.json
      - data/tasks/results.parquet
      - data/similarity/task_kl.parquet
      - data/similarity/task_neighbours.parquet
      - data/similarity/task_neighbour_variants.parquet
      - data/similarity/task_importance.parquet
      - data/similarity/task_painted.parquet
      - data/metrics/task_similarity.json
      - data/grasps/planned.parquet
      - data/grasps/planned
      - data/grasps/lift_frames.mcap
      - data/metrics/grasp_planning.json
      - data/prototypes/prototypes.parquet
      - data/prototypes/latent.parquet
      - data/metrics/prototypes.json
      - data/transfer/results.parquet
      - data/transfer/frames.mcap
      - data/metrics/transfer.json
    params:
      - report
      - demonstrate
    outs:
      - reports/index.html
      - reports/report.md
      - reports/figures

  summary:
    cmd: >-
      python stages/summary.py --metrics-dir data/metrics --summary data/metrics/summary.json
      --affordance-results data/affordances/results.parquet --task-results data/tasks/results.parquet
      --quality data/interim/segment_quality.parquet --plots data/plots
    deps:
      - stages/_common.py
      - stages/summary.py
      - src/holigrasp/__init__.py
      - src/holigrasp/errors.py
      - src/holigrasp/io/__init__.py
      - src/holigrasp/io/atomic.py
      - src/holigrasp/parallel.py
      - src/holigrasp/schema/__init__.py
      - src/holigrasp/schema/base.py
      - src/holigrasp/schema/parallel.py
      - data/metrics/affordances.json
      - data/metrics/tasks.json
      - data/metrics/similarity.json
      - data/metrics/uci_metric.json
      - data/metrics/uci_clustering.json
      - data/metrics/grasp_planning.json
      - data/metrics/transfer.json
      - data/affordances/results.parquet
      - data/tasks/results.parquet
      - data/interim/segment_quality.parquet
    metrics:
      - data/metrics/summary.json:
          cache: false
    outs:
      - data/plots

# Figures a reader compares across runs (`make plots`, or `dvc plots show` / `dvc plots diff <rev>` with internet):
# data plots from the summary stage's records (data/plots/*.json; grouped_bars is .dvc/plots/grouped_bars.json),
# then images the report stage draws.
plots:
  - Affordance F1, three methods:
      template: grouped_bars
      y_label: mean F1, random splits
      x: affordance
      y:
        data/plots/affordance_f1.json: [rlmca, knn, svm]
  - Task compatibility F1, four methods:
      template: grouped_bars
      y_label: mean F1, random splits
      x: task
      y:
        data/plots/task_f1.json: [rlmca, knn, svm, random]
  - UCI k-NN accuracy by metric-learning method:
      template: grouped_bars
      y_label: mean test accuracy
      x: dataset
      y:
        data/plots/uci_accuracy.json: [lmca, lmca_od, rlmca, lmnn, diag_lmnn]
  - Clustering AMI by method (labelled 30/70, d = 2):
      template: grouped_bars
      y_label: mean AMI
      x: dataset
      y:
        data/plots/clustering_ami.json: [cgplvm, gplvm, mbkm, gmm, ward, birch, ap, ms]
  - Segmentation IoU (captures per 0.05 bin):
      template: bar_horizontal
      x: captures
      y:
        data/plots/segmentation_iou.json: iou
  - reports/figures/segmentation_iou.png
  - reports/figures/uci_accuracy.png
  - reports/figures/affordance_kl.png
  - reports/figures/task_kl.png
  - reports/figures/cgplvm_latent.png
  - reports/figures/prototypes_5.png
  - reports/figures/transfer_matrix.png
