"""``make serve``: the ``retrain`` flow as a deployment on its cron schedule (``retrain.cron`` in ``params.yaml``).

One flow run at a time (``global_limit=1``): a run that would overlap a long one waits for it.
With ``PREFECT_API_URL`` unset, a local Prefect server is started first (``prefect server start`` on
127.0.0.1:4200, its database under ``PREFECT_HOME``, default ``.prefect/`` in the project) and
stopped when serving ends (Ctrl-C). With ``PREFECT_API_URL`` set (an existing server, or Prefect
Cloud after ``prefect cloud login``) the deployment registers there and this process runs its
scheduled flow runs. (Set it in the environment: a ``prefect cloud login`` profile lives in the
default home, which the private ``PREFECT_HOME`` here hides; ``PREFECT_API_KEY`` too for Cloud.)
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _wait_healthy(url: str, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(f"{url}/health", timeout=2) as response:
                if response.status == 200:
                    return
        except OSError:
            time.sleep(0.5)
    raise SystemExit(f"the Prefect server at {url} did not become healthy within {timeout_s:.0f} s")


def main() -> None:
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))  # stop the server we started on a plain kill too
    os.environ.setdefault("PREFECT_HOME", str(ROOT / ".prefect"))
    os.environ.setdefault("PREFECT_SERVER_ANALYTICS_ENABLED", "false")
    server = None
    if not os.environ.get("PREFECT_API_URL"):
        url = "http://127.0.0.1:4200/api"
        server = subprocess.Popen([sys.executable, "-m", "prefect", "server", "start", "--host", "127.0.0.1",
                                   "--port", "4200"], env=os.environ.copy())  # fmt: skip
        os.environ["PREFECT_API_URL"] = url
        _wait_healthy(url)
    from prefect.schedules import Cron

    from holigrasp.retraining.inbox import IntakeSettings

    from pipelines.retrain import retrain

    settings = IntakeSettings.load(ROOT / "params.yaml").retrain
    try:
        retrain.serve(name="nightly", schedule=Cron(settings.cron, timezone=settings.timezone),
                      parameters={"root": str(ROOT)}, tags=["holigrasp"], global_limit=1)  # fmt: skip
    finally:
        if server is not None:
            server.terminate()
            server.wait(timeout=30)


if __name__ == "__main__":
    main()
