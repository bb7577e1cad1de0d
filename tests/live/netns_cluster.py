#!/usr/bin/python3
"""Hosts with their own addresses and a real network between them.

The master, three slaves and the client each run in a network namespace of
their own (ip netns), joined by veth pairs to a bridge in a namespace of its
own, with addresses of 198.18.0.0/24 (a benchmarking range: only these test
hosts use it, never the machine's network). Token-bucket filters (tc tbf) on
both ends of every link shape it to a lab LAN (1 Gbit/s) or a slow link
(100 Mbit/s); this kernel has no netem, so no delay is added.

As a test (the default): under each link, the 35-frame orbit of the real CT
completes and every frame is byte-identical to `vrc render` of it; under the
LAN a slave's link goes down mid-orbit for 5 s and up again: the job
completes, byte-identical, and the slave takes part in the next job.

With --bench (bench/network): the same orbit on loopback, on the LAN and on
the slow link, reporting median frame time and bytes per frame by kind.

Needs root and ip netns; where namespaces cannot be made it prints why and
exits 77 (ctest's SKIP_RETURN_CODE). Everything it made is removed at the
end, whatever happened.

Usage: netns_cluster.py SOURCE_DIR BUILD_DIR [--bench] [--size WxH] [--frames N]
"""
import argparse
import json
import os
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from orbit_checks import references, same_frames, wait_for_frames

SKIP = 77
HOSTS = {"m": 1, "s1": 11, "s2": 12, "s3": 13, "c": 100}
SLAVES = ["s1", "s2", "s3"]
LINKS = {"lan": "1gbit", "slow": "100mbit"}


def run(*args, check=True, **kw):
    return subprocess.run(list(args), check=check, capture_output=True, text=True, **kw)


class Network:
    """The namespaces, veths and bridge of one run, named after this process."""

    def __init__(self):
        self.tag = f"vrc{os.getpid() % 100000}"
        self.made = []

    def ns(self, host):
        return f"{self.tag}-{host}"

    def up(self):
        br = self.ns("br")
        run("ip", "netns", "add", br)
        self.made.append(br)
        run("ip", "-n", br, "link", "add", "br0", "type", "bridge")
        run("ip", "-n", br, "link", "set", "br0", "up")
        for host, last in HOSTS.items():
            ns = self.ns(host)
            run("ip", "netns", "add", ns)
            self.made.append(ns)
            # Made in the host's namespace, one end moved to the bridge's.
            run("ip", "-n", ns, "link", "add", "eth0", "type", "veth", "peer", "name", f"p{host}")
            run("ip", "-n", ns, "link", "set", f"p{host}", "netns", br)
            run("ip", "-n", br, "link", "set", f"p{host}", "master", "br0")
            run("ip", "-n", br, "link", "set", f"p{host}", "up")
            run("ip", "-n", ns, "addr", "add", f"198.18.0.{last}/24", "dev", "eth0")
            run("ip", "-n", ns, "link", "set", "eth0", "up")
            run("ip", "-n", ns, "link", "set", "lo", "up")

    def shape(self, rate):
        # Both ends of each link: tbf shapes what leaves an interface. A burst
        # of 10 ms at the rate; packets queued past 50 ms are dropped.
        bits = {"1gbit": 1e9, "100mbit": 1e8}[rate]
        burst = int(bits / 8 / 100)
        for host in HOSTS:
            for ns, dev in ((self.ns(host), "eth0"), (self.ns("br"), f"p{host}")):
                run("ip", "netns", "exec", ns, "tc", "qdisc", "replace", "dev", dev, "root", "tbf", "rate", rate,
                    "burst", str(burst), "latency", "50ms")

    def link(self, host, state):
        run("ip", "-n", self.ns(host), "link", "set", "eth0", state)

    def down(self):
        for ns in reversed(self.made):
            run("ip", "netns", "pids", ns, check=False)
            pids = run("ip", "netns", "pids", ns, check=False).stdout.split()
            for pid in pids:
                run("kill", "-9", pid, check=False)
            run("ip", "netns", "del", ns, check=False)
        self.made = []


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def can_make_namespaces():
    if os.geteuid() != 0:
        return "not root: network namespaces need CAP_SYS_ADMIN"
    probe = f"vrcprobe{os.getpid()}"
    r = run("ip", "netns", "add", probe, check=False)
    if r.returncode != 0:
        return f"ip netns add failed: {r.stderr.strip()}"
    run("ip", "netns", "del", probe, check=False)
    return None


class Cluster:
    """The daemons, in their namespaces (or on loopback), and the client."""

    def __init__(self, src, build, work, net=None, pack="lz4"):
        self.src, self.build, self.work, self.net = Path(src), Path(build), Path(work), net
        self.procs = {}
        # Each host has its own ports in its namespace; on loopback, free ones.
        addr = (lambda h: f"198.18.0.{HOSTS[h]}") if net else (lambda h: "127.0.0.1")
        ports = [5555, 5561, 5562, 5563] if net else [free_port() for _ in range(4)]
        self.master_ep = f"tcp://{addr('m')}:{ports[0]}"
        cfg = [f'[master]\nendpoint = "{self.master_ep}"\ndata_root = "{self.src / "data"}"\n',
               f'[cluster]\nbrick_size = 32\npack_pixels = "{pack}"\n']
        for k, s in enumerate(SLAVES):
            cfg.append(f'[[slaves]]\nname = "slave-{k + 1}"\nendpoint = "tcp://{addr(s)}:{ports[k + 1]}"\n')
        (self.work / "cluster.toml").write_text("\n".join(cfg))

    def exec_in(self, host):
        return ["ip", "netns", "exec", self.net.ns(host)] if self.net else []

    def start(self):
        cfg = str(self.work / "cluster.toml")
        self.spawn("m", [str(self.build / "master/vrc-master"), "--config", cfg])
        for k, s in enumerate(SLAVES):
            self.spawn(s, [str(self.build / "slave/vrc-slave"), "--config", cfg, "--name", f"slave-{k + 1}"])
        self.wait_log("m", "joined", 3, 20)

    def spawn(self, host, args):
        log = open(self.work / f"{host}.log", "w")
        self.procs[host] = (subprocess.Popen(self.exec_in(host) + args, stdout=log, stderr=subprocess.STDOUT), log)

    def log(self, host):
        return (self.work / f"{host}.log").read_text(errors="replace")

    def wait_log(self, host, text, count, timeout):
        end = time.time() + timeout
        while time.time() < end:
            if self.log(host).count(text) >= count:
                return
            time.sleep(0.05)
        raise AssertionError(f"{host}: fewer than {count} lines with '{text}' after {timeout} s:\n{self.log(host)}")

    def orbit(self, out, flags, background=False):
        args = self.exec_in("c") + [str(self.build / "client/vrc"), "orbit", "cranium/cranium.nhdr", "--master",
                                     self.master_ep, "--timeout", "60", "--out", str(out)] + flags
        if background:
            return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        r = subprocess.run(args, capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            raise AssertionError(f"vrc orbit failed ({r.returncode}):\n{r.stderr}\n--- master\n{self.log('m')}")
        return r

    def stop(self):
        for host, (p, log) in self.procs.items():
            if p.poll() is None:
                p.terminate()
        for host, (p, log) in self.procs.items():
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
            log.close()


def frame_flags(size, frames):
    return ["--tf", "ct-bone", "--size", size, "--azimuth", "180", "--frames", str(frames), "--step-deg", "5"]


def frame_figures(out):
    """Median frame time over frames 2.. (frame 1 carries the deal), and bytes of bricks a frame, mean."""
    stats = json.loads((out / "stats.json").read_text())
    frames = stats["frames"][1:]
    wall = statistics.median(f["wall_s"] for f in frames)
    # Bricks move in bursts, on the frames whose views need them: a mean, not a median.
    bricks = statistics.mean(sum(s.get("bytes_received", 0) for s in f["slaves"]) for f in frames)
    return wall, bricks, stats


def test(args, net, src, build, work):
    ref = references(build, src, work, args.size, args.frames)
    c = Cluster(src, build, work, net)
    try:
        c.start()
        for name, rate in LINKS.items():
            net.shape(rate)
            out = work / f"orbit-{name}"
            c.orbit(out, frame_flags(args.size, args.frames))
            same_frames(out, ref, args.frames)
            wall, bricks, _ = frame_figures(out)
            print(f"netns: {name} ({rate}): {args.frames} frames byte-identical, median frame {wall * 1000:.1f} ms")
        # A slave's link down mid-orbit, for longer than heartbeat x liveness, then up again.
        net.shape(LINKS["lan"])
        out = work / "orbit-cut"
        p = c.orbit(out, frame_flags(args.size, args.frames), background=True)
        lines = wait_for_frames(p, 5)
        net.link("s2", "down")
        time.sleep(5)
        net.link("s2", "up")
        err = p.communicate(timeout=300)[1]
        assert p.returncode == 0, f"the orbit with a cut link failed:\n{err}\n--- master\n{c.log('m')}"
        same_frames(out, ref, args.frames)
        lost = re.search(r"slave slave-2 \(\d+\) lost", c.log("m"))
        assert lost, c.log("m")
        print(f"netns: slave-2's link down 5 s after frame {lines}: {args.frames} frames byte-identical")
        # It comes back (heard from again, or registered afresh) and takes part in the next job.
        back = lambda: re.search(r"slave slave-2 \(\d+\) (is back|joined)", c.log("m")[lost.end():])
        end = time.time() + 40
        while not back() and time.time() < end:
            time.sleep(0.1)
        assert back(), f"slave-2 did not come back:\n{c.log('m')}\n--- slave-2\n{c.log('s2')}"
        out = work / "orbit-after"
        c.orbit(out, frame_flags(args.size, 6))
        same_frames(out, ref, 6)
        _, _, stats = frame_figures(out)
        computed = sum(s["computed"] for f in stats["frames"] for s in f["slaves"] if s["name"] == "slave-2")
        assert computed > 0, f"slave-2 computed nothing in the next job:\n{c.log('m')}"
        print(f"netns: slave-2 back: it computed {computed} pixels of the next job's 6 frames")
    finally:
        c.stop()


def bench(args, net, src, build, work):
    rows = []
    for pack in ("plain", "lz4", "deflate"):
        for name in ["loopback"] + list(LINKS):
            c = Cluster(src, build, work, None if name == "loopback" else net, pack)
            if name != "loopback":
                net.shape(LINKS[name])
            try:
                c.start()
                out = work / f"bench-{name}-{pack}"
                c.orbit(out, frame_flags(args.size, args.frames))
                wall, bricks, stats = frame_figures(out)
                frames = stats["frames"][1:]
                busy = sum(s.get("busy_s", 0) for f in frames for s in f["slaves"])
                idle = sum(s.get("idle_s", 0) for f in frames for s in f["slaves"])
                results = statistics.median(f["result_bytes"] for f in frames)
                mean = statistics.mean(f["wall_s"] for f in frames)
                rows.append((name, pack, wall, mean, results, bricks, idle / max(busy + idle, 1e-9)))
            finally:
                c.stop()
    base = rows[0][2]
    print(f"bench/network: the {args.frames}-frame CT orbit at {args.size}, 3 slaves, frames 2..{args.frames}: median "
          f"and mean frame time, result bytes a frame (median), brick bytes a frame (mean), the slaves' idle share")
    print(f"{'link':9} {'pixels':9} {'median':>9} {'x loopback':>10} {'mean':>9} {'results B':>10} {'bricks B':>9} "
          f"{'idle':>5}")
    for name, pack, wall, mean, results, bricks, idle in rows:
        print(f"{name:9} {pack:9} {wall * 1000:6.1f} ms {wall / base:10.2f} "
              f"{mean * 1000:6.1f} ms {results:10.0f} {bricks:9.0f} {idle:5.2f}")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("src")
    p.add_argument("build")
    p.add_argument("--bench", action="store_true")
    p.add_argument("--size", default="256x256")
    p.add_argument("--frames", type=int, default=35)
    args = p.parse_args()
    src, build = Path(args.src).resolve(), Path(args.build).resolve()
    if not (src / "data/cranium/cranium.nhdr").exists():
        print("netns: skipped: the sample CT is missing (run scripts/prepare-data)")
        return SKIP
    why = can_make_namespaces()
    if why:
        print(f"netns: skipped: {why}")
        return SKIP
    net = Network()
    with tempfile.TemporaryDirectory(prefix="vrc-netns-") as work:
        try:
            net.up()
            (bench if args.bench else test)(args, net, src, build, Path(work))
        finally:
            net.down()
    return 0


if __name__ == "__main__":
    sys.exit(main())
