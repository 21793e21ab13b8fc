#!/usr/bin/env python3
"""The hostile-input probe of issue 30: every case of the issue's lists run on one or more
whitted binaries, within a time limit and an address-space limit, with wall time, peak resident
memory, the exit and the first line of stderr printed as a Markdown table, one column group per
binary. Use it to compare a build before and after a change:

    scripts/hostile-probe.py OLD_BINARY NEW_BINARY [--only SUBSTRING] [--time S] [--memory GIB]

It writes its scenes and meshes under target/hostile-probe/ (the OBJ of a million triangles
takes a minute to write the first time and is kept). Cases that need root (a device node made
with mknod) are skipped otherwise. Nothing outside that directory is written: the "/dev/full"
output case uses a copy of the device node made there, so that a binary that replaces what the
path names replaces only the copy.
"""

import argparse
import os
import resource
import shutil
import signal
import stat
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORK = os.path.join(ROOT, "target", "hostile-probe")


def sphere(c, r, m='"m"'):
    return f"(shape: Sphere(center: ({c[0]}, {c[1]}, {c[2]}), radius: {r}), material: {m})"


def scene(objects, lights=None, extra="", materials='"m": (color: (0.8, 0.3, 0.2))'):
    lights = lights or ["Point(position: (-20, 30, 10), color: (1, 1, 1))"]
    return (
        f"({extra}materials: {{{materials}}}, lights: [{', '.join(lights)}],"
        f" objects: [{', '.join(objects)}])\n"
    )


def write(name, text, mode="w"):
    path = os.path.join(WORK, name)
    with open(path, mode) as f:
        f.write(text)
    return path


def torus_knot_obj(name, rings, sides):
    """An OBJ from the repository's example, written once."""
    path = os.path.join(WORK, name)
    if not os.path.exists(path):
        with open(path + ".part", "w") as f:
            subprocess.run(
                ["cargo", "run", "-q", "--release", "--example", "torus-knot", "--",
                 str(rings), str(sides)],
                cwd=ROOT, stdout=f, check=True)
        os.rename(path + ".part", path)
    return path


def cases():
    """(name, args, stdin bytes or None, set-up function or None, check function or None)."""
    out = os.path.join(WORK, "out.png")
    small = ["--size", "20x20", "-o", out]
    c = []

    def output_case(name, make, check):
        target = os.path.join(WORK, name)

        def setup():
            if os.path.lexists(target):
                os.remove(target)
            make(target)

        c.append((f"output: {name}", ["--size", "20x20", "--stats-json", target, "-o", out],
                  None, setup, lambda: check(target)))

    if os.geteuid() == 0:
        output_case("full-device",
                    lambda p: os.mknod(p, 0o666 | stat.S_IFCHR, os.makedev(1, 7)),
                    lambda p: "still a device" if stat.S_ISCHR(os.lstat(p).st_mode)
                    else "REPLACED by a regular file")
    output_case("symlink",
                lambda p: (write("symlink-target.json", ""), os.symlink("symlink-target.json", p)),
                lambda p: ("link kept" if os.path.islink(p) else "LINK REPLACED") + ", target " +
                ("written" if os.path.getsize(os.path.join(WORK, "symlink-target.json")) > 0
                 else "NOT written"))

    c.append(("read: --scene /dev/zero", ["--scene", "/dev/zero"] + small, None, None, None))
    c.append(("read: --scene /dev/urandom", ["--scene", "/dev/urandom"] + small, None, None, None))
    c.append(("read: --scene - < 3 GiB of zeros", ["--scene", "-"] + small, "zeros", None, None))
    mesh_zero = write("mesh-zero.ron", scene(['(shape: Mesh(path: "/dev/zero"), material: "m")']))
    c.append(("read: Mesh(path: \"/dev/zero\")", ["--scene", mesh_zero] + small, None, None,
              None))
    fifo = os.path.join(WORK, "scene.fifo")

    def make_fifo():
        if not os.path.exists(fifo):
            os.mkfifo(fifo)
    c.append(("read: a FIFO as scene", ["--scene", fifo] + small, None, make_fifo, None))

    for n in (10_000, 100_000):
        lights = [f"Point(position: ({i % 100 - 50}, {i // 100 % 100}, 20), color: (0.0001, 0.0001,"
                  f" 0.0001))" for i in range(n)]
        path = write(f"lights-{n}.ron", scene([sphere((0, 0, -60), 8)], lights))
        c.append((f"cost: {n} lights", ["--scene", path] + small, None, None, None))
    overlap = write("overlap-30000.ron", scene(
        [sphere((0.001 * (i % 7), 0, -60), 8) for i in range(30_000)]))
    c.append(("cost: 30000 equal spheres", ["--scene", overlap] + small, None, None, None))

    knot = torus_knot_obj("knot-1m.obj", 1000, 500)
    mesh_refs = lambda k: [
        f'(shape: Mesh(path: "{knot}", transform: (translate: ({3 * (i % 10) - 15}, '
        f'{3 * (i // 10) - 15}, -80))), material: "m")' for i in range(k)]
    ten = write("mesh-10.ron", scene(mesh_refs(10)))
    c.append(("cost: 10 references to a 10^6-triangle OBJ", ["--scene", ten] + small, None, None,
              None))
    hundred = write("mesh-100.ron", scene(mesh_refs(100)))
    c.append(("cost: 100 references to it", ["--scene", hundred] + small, None, None, None))

    glass = '"g": (color: (0.9, 0.9, 1), reflectivity: 0.5, refractivity: 0.45, ' \
        'transparency: 0.5, refractive_index: 1.5), "mirror": (reflectivity: 0.9)'
    nested = [sphere((0, 0, -60), 20 - 0.9 * k, '"g"') for k in range(20)]
    walls = []
    for axis in range(3):
        for side in (-1, 1):
            lo, hi = [-100, -100, -160], [100, 100, 40]
            if side < 0:
                hi[axis] = lo[axis] + 1
            else:
                lo[axis] = hi[axis] - 1
            walls.append(f"(shape: Box(min: ({lo[0]}, {lo[1]}, {lo[2]}), max: ({hi[0]}, {hi[1]},"
                         f" {hi[2]})), material: \"mirror\")")
    deep = write("nested-glass.ron", scene(
        nested + walls, ["Point(position: (0, 50, 0), color: (1, 1, 1))"],
        extra="max_depth: 64, camera: (eye: (0, 0, 30), look_at: (0, 0, -60)), ",
        materials=glass))
    c.append(("time: 20 nested glass spheres in a mirror box, depth 64", ["--scene", deep] + small,
              None, None, None))

    c.append(("name: 250-byte output name",
              ["--size", "4x4", "-o", os.path.join(WORK, "n" * 246 + ".png")], None, None, None))
    bom = write("bom.ron", "\ufeff" + scene([sphere((0, 0, -60), 8)]))
    c.append(("message: a UTF-8 byte order mark", ["--scene", bom] + small, None, None, None))
    far = write("far-eye.ron", scene([sphere((0, 0, 0), 1e140)],
                                     extra="camera: (eye: (1e150, 0, 0), look_at: (-1e150, 0, 0)), "))
    c.append(("message: eye and look_at at ±1e150", ["--scene", far] + small, None, None, None))
    big_plane = write("plane-1e77.ron", scene(
        ["(shape: Plane(corners: [(-1e77, -10, 1e77), (1e77, -10, 1e77), (1e77, -10, -1e77),"
         " (-1e77, -10, -1e77)]), material: \"m\")"]))
    c.append(("message: a plane at ±1e77", ["--scene", big_plane] + small, None, None, None))
    dup = write("duplicate.ron", scene([sphere((0, 0, -60), 8)],
                                       materials='"m": (color: (1, 0, 0)), "m": (color: (0, 1, 0))'))
    c.append(("message: a material defined twice", ["--scene", dup] + small, None, None, None))
    long_name = write("long-name.ron", scene([sphere((0, 0, -60), 8, '"' + "x" * 10_000_000 + '"')]))
    c.append(("message: a 10 MB material name", ["--scene", long_name] + small, None, None, None))
    brackets = write("brackets.ron", scene(
        ["(shape: Sphere(center: [0, 0, -40], radius: 8), material: \"m\")"]))
    c.append(("message: [0,0,-40] as a vector", ["--scene", brackets] + small, None, None, None))
    unquoted = write("unquoted.ron", scene([sphere((0, 0, -40), 8)],
                                           materials="m: (color: (1, 0, 0))"))
    c.append(("message: an unquoted material name", ["--scene", unquoted] + small, None, None,
              None))
    skew = write("skew.ron", scene(["(shape: Plane(corners: [(-10, -10, -50), (10, -10, -50),"
                                    " (10, 10, -50), (-10, 10, -40)]), material: \"m\")"]))
    c.append(("message: a non-planar quad", ["--scene", skew] + small, None, None, None))
    missing = write("missing-obj.ron", scene(['(shape: Mesh(path: "nowhere/knot.obj"),'
                                              ' material: "m")']))
    c.append(("message: a missing OBJ", ["--scene", missing] + small, None, None, None))
    return c


def run(binary, args, stdin, limit_s, limit_gib):
    """Runs `binary args` bounded; returns (seconds, peak MiB, exit, first stderr line)."""
    limit = limit_gib << 30

    def bound():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    started = time.monotonic()
    proc = subprocess.Popen([binary] + args, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, preexec_fn=bound, cwd=WORK)
    killed = []
    timer = threading.Timer(limit_s, lambda: (killed.append(1), proc.send_signal(signal.SIGKILL)))
    timer.start()

    def feed():
        try:
            if stdin == "zeros":
                block = bytes(1 << 20)
                for _ in range(3 << 10):
                    proc.stdin.write(block)
            elif stdin:
                proc.stdin.write(stdin)
        except (BrokenPipeError, OSError):
            pass
        try:
            proc.stdin.close()
        except OSError:
            pass

    feeder = threading.Thread(target=feed)
    feeder.start()
    err = []
    reader = threading.Thread(target=lambda: err.append(proc.stderr.read()))
    reader.start()
    _, status, usage = os.wait4(proc.pid, 0)
    seconds = time.monotonic() - started
    timer.cancel()
    proc.returncode = os.waitstatus_to_exitcode(status)
    feeder.join(5)
    reader.join()
    text = err[0].decode("utf-8", "replace") if err else ""
    lines = [l for l in text.splitlines() if l.strip() and not l.startswith("rendering:")]
    first = lines[0] if lines else ""
    if len(first) > 160:
        first = first[:160] + f"… ({len(first)} chars)"
    if killed:
        exit = f"killed at {limit_s:.0f} s"
    elif proc.returncode < 0:
        exit = f"signal {-proc.returncode}"
    else:
        exit = str(proc.returncode)
    return seconds, usage.ru_maxrss / 1024, exit, first, len(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("binaries", nargs="+")
    p.add_argument("--only", default="")
    p.add_argument("--time", type=float, default=60)
    p.add_argument("--memory", type=int, default=6, help="address-space limit, GiB")
    a = p.parse_args()
    os.makedirs(WORK, exist_ok=True)
    binaries = [os.path.abspath(b) for b in a.binaries]
    print(f"limits: {a.time:.0f} s, {a.memory} GiB address space; binaries: "
          + ", ".join(binaries))
    print()
    head = "| case |" + "".join(f" s | MiB | exit | stderr ({i + 1}) |" for i in range(len(binaries)))
    print(head)
    print("|---|" + "---|---|---|---|" * len(binaries))
    for name, args, stdin, setup, check in cases():
        if a.only not in name:
            continue
        row = f"| {name} |"
        for b in binaries:
            if setup:
                setup()
            s, mib, exit, first, count = run(b, args, stdin, a.time, a.memory)
            note = first.replace("|", "\\|")
            if count > 1:
                note += f" (+{count - 1} lines)"
            if check:
                note += f" [{check()}]"
            row += f" {s:.2f} | {mib:.0f} | {exit} | {note} |"
            sys.stdout.flush()
        print(row, flush=True)


if __name__ == "__main__":
    main()
