# The holigrasp pipeline. Every path a stage reads or writes is passed on its command line.
stages:
  render:
    cmd: >-
      python stages/render.py --params params.yaml
      --catalogue src/holigrasp/catalogue/objects.yaml
      --objects data/raw/objects.parquet --captures data/raw/captures.parquet
      --mcap-dir data/raw/captures --metrics data/metrics/render.json --no-progress
    deps:
      - stages/render.py
      - stages/_common.py
      - src/holigrasp/catalogue
      - src/holigrasp/sim
      - src/holigrasp/io
      - src/holigrasp/camera.py
      - src/holigrasp/params.py
      - src/holigrasp/seeding.py
      - src/holigrasp/affordances.py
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

  report:
    cmd: >-
      python stages/report.py --params params.yaml
      --objects data/raw/objects.parquet --captures data/raw/captures.parquet
      --html reports/index.html --markdown reports/report.md --figures reports/figures
    deps:
      - stages/report.py
      - stages/_common.py
      - src/holigrasp/report
      - src/holigrasp/io
      - src/holigrasp/affordances.py
      - data/raw/objects.parquet
      - data/raw/captures.parquet
      - data/raw/captures
    params:
      - report
    outs:
      - reports/index.html
      - reports/report.md
      - reports/figures
