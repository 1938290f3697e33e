"""Ingesting a long recording: peak memory and time of ours against rosbags reading the same file.

One recording of 300 frames (640 × 480 ``rgb8`` colour, ``16UC1`` depth, a CameraInfo each;
uncompressed chunks, about 460 MB) is written once. Ours is the ``render`` stage's ingest,
:func:`holigrasp.io.ingest.ingest_recordings`: index pass, pairing, decoding, 300 canonical
captures written (zstd). The peer is rosbags' ``AnyReader`` deserialising every message of the file
— reading only, no pairing or writing. Each run is a fresh process (one BLAS thread) that reports
its own peak resident memory (``VmHWM``, imports included); the target is ours well under 1 GB
whatever the recording's length (memory holds a few frames).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer

from holigrasp.camera import Intrinsics
from holigrasp.io import ros2

from timing import conditions, interleaved, pooled, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
FRAMES, WIDTH, HEIGHT = 300, 640, 480
RUNS = 10  # timed runs (fresh processes) of each contender in all, shared among run.py's rounds

OURS = (
    """
import sys, pathlib
from holigrasp.catalogue.catalogue import load_catalogue
from holigrasp.io.ingest import ingest_recordings
from holigrasp.schema.render import McapSourceParams
d = pathlib.Path(sys.argv[1])
params = McapSourceParams(directory=str(d / "in"), labels=str(d / "labels.yaml"), max_sync_ns=1000000, frame_stride=1)
out = d / "out"; out.mkdir(exist_ok=True)
_, captures, _ = ingest_recordings(params, load_catalogue(), out, "out", "16UC1")
assert len(captures) == FRAMES, len(captures)
""".replace("FRAMES", str(FRAMES))
    + "\n"
    + "PEAK"
)

PEER = (
    """
import sys, pathlib
from rosbags.highlevel import AnyReader
n = 0
with AnyReader([pathlib.Path(sys.argv[1]) / "in" / "long.mcap"]) as reader:
    for connection, _, raw in reader.messages():
        reader.deserialize(raw, connection.msgtype)
        n += 1
assert n == MESSAGES, n
""".replace("MESSAGES", str(3 * FRAMES))
    + "\n"
    + "PEAK"
)


# The run's own peak resident memory: VmHWM of this process image, not ru_maxrss, which also counts the
# pages of the (large) parent that the child had between fork and exec.
PEAK_REPORT = 'print([line.split()[1] for line in open("/proc/self/status") if line.startswith("VmHWM")][0])'


def write_long_recording(path: Path) -> int:
    """The benchmark's recording; its size in bytes."""
    rng = np.random.default_rng(0)
    intr = Intrinsics(WIDTH, HEIGHT, 525.0, 525.0, WIDTH / 2 - 0.5, HEIGHT / 2 - 1.0)
    with open(path, "wb") as stream:
        writer = Writer(stream, compression=CompressionType.NONE)
        writer.start(profile="ros2", library="bench")
        ids = {n: writer.register_schema(name=n, encoding="ros2msg", data=ros2.SCHEMAS[n].encode())
               for n in ("sensor_msgs/msg/Image", "sensor_msgs/msg/CameraInfo")}  # fmt: skip
        topics = {"c": ("/camera/color/image_raw", "sensor_msgs/msg/Image"),
                  "d": ("/camera/depth/image_raw", "sensor_msgs/msg/Image"),
                  "i": ("/camera/color/camera_info", "sensor_msgs/msg/CameraInfo")}  # fmt: skip
        channel = {k: writer.register_channel(topic=t, message_encoding="cdr", schema_id=ids[s])
                   for k, (t, s) in topics.items()}  # fmt: skip
        image, info = ros2.encoder("sensor_msgs/msg/Image"), ros2.encoder("sensor_msgs/msg/CameraInfo")
        base_depth = np.linspace(600, 1400, WIDTH * HEIGHT).reshape(HEIGHT, WIDTH).astype("<u2")
        for k in range(FRAMES):
            t = k * 33_333_333
            rgb = rng.integers(0, 256, (HEIGHT, WIDTH, 3), dtype=np.uint8)
            writer.add_message(channel["i"], t, info(ros2.camera_info_message(intr.K, WIDTH, HEIGHT, t, "cam")), t)
            writer.add_message(channel["c"], t, image(ros2.image_message(rgb, "rgb8", t, "cam")), t)
            writer.add_message(channel["d"], t, image(ros2.image_message(base_depth + k, "16UC1", t, "cam")), t)
        writer.finish()
    return path.stat().st_size


def peak_run(code: str, work: Path, peaks: list[float]) -> None:
    """Run ``code`` in a fresh single-threaded interpreter; append its peak resident memory (MB)."""
    env = os.environ | {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    script = code.replace("PEAK", PEAK_REPORT)
    done = subprocess.run([sys.executable, "-c", script, str(work)], env=env, cwd=ROOT, capture_output=True, text=True)
    if done.returncode:
        raise RuntimeError(f"benchmark run failed ({done.returncode}): {done.stderr[-500:]}")
    peaks.append(int(done.stdout.split()[-1]) / 1024.0)  # VmHWM is in kB


def run() -> dict:
    with tempfile.TemporaryDirectory(prefix="holigrasp-bench-ingest-") as scratch:
        work = Path(scratch)
        (work / "in").mkdir()
        size = write_long_recording(work / "in" / "long.mcap")
        (work / "labels.yaml").write_text(json.dumps({"long.mcap": {"category": "mug"}}), encoding="utf-8")
        peaks: dict[str, list[float]] = {"ours": [], "peer": []}
        times = interleaved({"ours": lambda: peak_run(OURS, work, peaks["ours"]),
                             "peer": lambda: peak_run(PEER, work, peaks["peer"])}, repeats=RUNS, warmup=0)  # fmt: skip
        peaks = pooled(peaks)  # with the earlier rounds', as the times are (run.py --rounds)
    rows = [
        [f"ingest_recordings, ours (index, pair, decode, write {FRAMES} captures)", "s", spread(times["ours"]), ""],
        ["", "peak resident MB", spread(peaks["ours"]), ""],
        ["rosbags AnyReader, deserialise every message (peer, reading only)", "s", spread(times["peer"]),
         ratio(times["peer"], times["ours"])],
        ["", "peak resident MB", spread(peaks["peer"]), ratio(peaks["peer"], peaks["ours"])],
    ]  # fmt: skip
    return {
        "title": f"Ingest of one {FRAMES}-frame {WIDTH}×{HEIGHT} recording ({size / 1e6:.0f} MB)",
        "columns": ["what", "unit", f"median (min–max) of {RUNS} interleaved runs", "peer / ours, run by run"],
        "rows": rows,
        "notes": "Each run is a fresh process (interpreter start included in the time). Target: ours well under "
                 f"1 GB peak whatever the recording's length. {conditions()}.",
    }  # fmt: skip
