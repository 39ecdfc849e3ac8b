"""Writes frames to an mcap sink in a loop until killed (run by test_mcap_sink).

Usage: python _mcap_kill_writer.py RUN_DIR N_PARTICLES CHUNK_MB
After each frame whose write put a chunk on disk, prints "flushed <frames written>".
"""
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _synth as S  # noqa: E402

from mpsframe.sinks.mcap_sink import McapParams, McapSink  # noqa: E402


def main():
    run_dir, n, chunk_mb = Path(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
    sink = McapSink(McapParams(chunk_size_mb=chunk_mb, flush_every_wall_s=None))
    sink.open(S.run_info(run_dir, 2, n))
    path = run_dir / "run.mcap"
    size = os.path.getsize(path)
    for i in range(100000):
        sink.write(S.frame(i, n, 2))
        new = os.path.getsize(path)  # what the kernel has: survives SIGKILL
        if new != size:
            size = new
            print(f"flushed {i + 1}", flush=True)


if __name__ == "__main__":
    main()
