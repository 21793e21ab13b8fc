#!/usr/bin/env python3
"""What splitting a frame into tiles costs, in instructions: counts that machine load cannot move.

    scripts/tile-instructions.py K T [WHITTED_ARGS...]

Under callgrind (one thread each), counts the instructions of the whole render and of each of T
column strips (`--crop-window i/T,(i+1)/T,0,1`), each strip a process of its own with its load,
plan and PNG. Prints:
  - overhead: all strips' instructions over the whole render's (what the tiles add);
  - balance: the wall time of K workers taking the strips in order, each the next free one (as
    GNU parallel or a Slurm array hands them out), over a perfect split of the whole render
    in K, both at the same instructions per second: the ratio the wall-time target is about,
    with the machine's noise taken out (it leaves out what threads of one process share and
    what K processes' caches cost; scripts/tile-overhead.sh measures those, noise and all).

Example: scripts/tile-instructions.py 2 2 2 --size 400x400
"""

import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def instructions(binary, args, work):
    out = os.path.join(work, "cg.out")
    subprocess.run(
        ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", binary, *args,
         "--threads", "1"],
        check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(out) as f:
        for line in f:
            m = re.match(r"^(summary|totals):\s+(\d+)", line)
            if m:
                return int(m.group(2))
    sys.exit("tile-instructions: no total in callgrind's output")


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    k, t = int(sys.argv[1]), int(sys.argv[2])
    args = sys.argv[3:]
    binary = os.environ.get("WHITTED", os.path.join(ROOT, "target/release/whitted"))
    with tempfile.TemporaryDirectory() as work:
        whole = instructions(binary, [*args, "-o", os.path.join(work, "whole.png")], work)
        strips = [
            instructions(binary, [*args, "--crop-window", f"{i}/{t},{i + 1}/{t},0,1",
                                  "-o", os.path.join(work, f"tile-{i}.png")], work)
            for i in range(t)
        ]
        # Each strip goes to the worker that is free first.
        workers = [0] * k
        for s in strips:
            workers[workers.index(min(workers))] += s
        print(f"whole: {whole / 1e6:.1f} M instructions; strips: "
              + ", ".join(f"{s / 1e6:.1f}" for s in strips) + " M")
        print(f"K = {k}, {t} strips: overhead {sum(strips) / whole:.4f}; "
              f"balance (K workers' longest over whole / K) {max(workers) / (whole / k):.4f}")


if __name__ == "__main__":
    main()
