#!/usr/bin/python3
"""The compose cluster, started for real.

Uses the Docker engine that answers (DOCKER_HOST, or the default socket); if
none does and `dockerd` is installed, starts a private one (its own data
root and socket under /tmp, stopped at the end). Without a registry it makes
the base image with scripts/docker-base-image. Then, with ./data prepared:

1. builds the image, `docker-compose up --scale slave=4`, submits a 12-frame
   orbit of the real CT from the host: every frame byte-identical to
   `vrc render` of its camera;
2. during a second orbit, `docker kill`s one slave and disconnects another
   from the compose network for 5 s: every frame arrives, byte-identical;
3. `docker restart`s the master between jobs: the slaves come back by
   themselves and the next job completes;
4. `up --scale slave=6` while idle: the next job, submitted as the README
   does (`docker-compose run --rm client vrc orbit ... --out /out/...`),
   has 6 slaves and writes its frames into ./out, byte-identical.

Everything is torn down at the end, whatever happened. Exits 77 (skipped,
with the reason) where no engine can run, or with VRC_DOCKER_TEST=0 (a clean
image build takes some 6 minutes on 2 cores).

Usage: docker_cluster.py SOURCE_DIR BUILD_DIR
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from orbit_checks import references, same_frames, wait_for_frames

SKIP = 77
PROJECT = "vrctest"
# The client service writes below ./out of the checkout: a folder of the test's own, removed at the end.
OUT_NAME = f"docker-test-{os.getpid()}"


def sh(*args, check=True, timeout=1800, **kw):
    r = subprocess.run(list(args), capture_output=True, text=True, timeout=timeout, **kw)
    if check and r.returncode != 0:
        raise AssertionError(f"{' '.join(args)} failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return r


def engine_answers(env):
    return subprocess.run(["docker", "info"], capture_output=True, env=env).returncode == 0


def start_private_engine(work):
    if not shutil.which("dockerd"):
        return None, "no Docker engine answers and dockerd is not installed (apt-get install docker.io)"
    sock = work / "docker.sock"
    log = open(work / "dockerd.log", "w")
    p = subprocess.Popen(["dockerd", "--data-root", str(work / "docker-root"), "--host", f"unix://{sock}",
                          "--pidfile", str(work / "docker.pid"), "--exec-root", str(work / "docker-exec")],
                         stdout=log, stderr=subprocess.STDOUT)
    env = dict(os.environ, DOCKER_HOST=f"unix://{sock}")
    for _ in range(60):
        if engine_answers(env):
            return (p, env), None
        if p.poll() is not None:
            break
        time.sleep(0.5)
    p.kill()
    return None, f"dockerd did not start: {(work / 'dockerd.log').read_text()[-500:]}"


class Compose:
    def __init__(self, src, env):
        self.src, self.env = src, env

    def __call__(self, *args, env=None, **kw):
        return sh("docker-compose", "-p", PROJECT, "-f", str(self.src / "docker-compose.yml"), *args, cwd=self.src,
                  env=dict(self.env, **(env or {})), **kw)

    def logs(self, service):
        return self("logs", "--no-color", service, check=False).stdout

    def containers(self, service):
        return self("ps", "-q", service).stdout.split()


def wait(what, predicate, timeout):
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return
        time.sleep(0.5)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def orbit(build, out, frames, background=False):
    args = [str(build / "client/vrc"), "orbit", "cranium/cranium.nhdr", "--master", "tcp://127.0.0.1:5555", "--tf",
            "ct-bone", "--size", "256x256", "--azimuth", "180", "--frames", str(frames), "--step-deg", "5",
            "--timeout", "120", "--out", str(out)]
    if background:
        return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    r = subprocess.run(args, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, f"vrc orbit failed ({r.returncode}):\n{r.stderr}"
    return r


def slaves_in(out):
    return [len(f["slaves"]) for f in json.loads((out / "stats.json").read_text())["frames"]]


def scenario(src, build, env, work):
    t0 = time.time()
    sh(str(src / "scripts/docker-base-image"), env=env)
    t_base = time.time()
    # VRC_DOCKER_IMAGE_READY=1: vrc:latest is built already (a second run by hand).
    if os.environ.get("VRC_DOCKER_IMAGE_READY") != "1":
        sh("docker", "build", "-t", "vrc:latest", str(src), env=dict(env, DOCKER_BUILDKIT="0"), timeout=3600)
    t_build = time.time()
    size = sh("docker", "image", "inspect", "vrc:latest", "--format", "{{.Size}}", env=env).stdout.strip()
    print(f"docker: base image {t_base - t0:.0f} s, image build {t_build - t_base:.0f} s, runtime image "
          f"{int(size) / 1e6:.0f} MB")
    ref = references(build, src, work, "256x256", 35)
    compose = Compose(src, env)
    try:
        compose("up", "-d", "--no-build", "--scale", "slave=4")
        wait("4 slaves joined", lambda: compose.logs("master").count("joined") >= 4, 60)
        out = work / "orbit-1"
        orbit(build, out, 12)
        same_frames(out, ref, 12)
        print(f"docker: 1. 12 frames on {max(slaves_in(out))} slaves, byte-identical")

        # 2. A slave killed and another cut off for 5 s during an orbit.
        slaves = compose.containers("slave")
        network = f"{PROJECT}_default"
        p = orbit(build, work / "orbit-2", 35, background=True)
        wait_for_frames(p, 5)
        sh("docker", "kill", slaves[0], env=env)
        sh("docker", "network", "disconnect", network, slaves[1], env=env)
        time.sleep(5)
        sh("docker", "network", "connect", network, slaves[1], env=env)
        err = p.communicate(timeout=600)[1]
        assert p.returncode == 0, f"the orbit with a killed and a cut slave failed:\n{err}\n{compose.logs('master')}"
        same_frames(work / "orbit-2", ref, 35)
        print("docker: 2. a slave killed and another cut off for 5 s mid-orbit: 35 frames byte-identical")
        sh("docker", "start", slaves[0], env=env)
        # Both take part in the next job: the killed one restarted, the cut one perhaps at a new address.
        # A slave's name is its host name, the container's short id; each has joined twice by then.
        rejoined = lambda c: len(re.findall(rf"slave {c[:12]} \(\d+\) joined", compose.logs("master"))) >= 2
        wait("the killed and the cut slave back", lambda: rejoined(slaves[0]) and rejoined(slaves[1]), 90)
        time.sleep(2)
        out = work / "orbit-2b"
        orbit(build, out, 6)
        same_frames(out, ref, 6)
        assert max(slaves_in(out)) == 4, (f"the job after the kill and the cut had {slaves_in(out)} slaves:\n"
                                          f"{compose.logs('master')[-6000:]}\n{compose.logs('slave')[-6000:]}")
        print("docker: 2. then the next job ran on all 4 slaves, byte-identical")

        # 3. The master restarted between jobs: the slaves come back by themselves.
        sh("docker", "restart", compose.containers("master")[0], env=env)
        wait("the slaves back with the restarted master",
             lambda: compose.logs("master").split("listening on")[-1].count("joined") >= 4, 90)
        out = work / "orbit-3"
        orbit(build, out, 6)
        same_frames(out, ref, 6)
        print(f"docker: 3. master restarted: the next job ran on {max(slaves_in(out))} slaves, byte-identical")

        # 4. Scaled up while idle: the new slaves take part in the next job, submitted by the client service.
        compose("up", "-d", "--no-build", "--no-recreate", "--scale", "slave=6")
        wait("6 slaves", lambda: compose.logs("master").split("listening on")[-1].count("joined") >= 6, 60)
        time.sleep(2)
        out = src / "out" / OUT_NAME
        compose("run", "--rm", "client", "vrc", "orbit", "cranium/cranium.nhdr",
                "--master", "tcp://master:5555", "--tf", "ct-bone", "--size", "256x256", "--azimuth", "180",
                "--frames", "6", "--step-deg", "5", "--timeout", "120", "--out", f"/out/{OUT_NAME}", timeout=900,
                env={"VRC_UID": str(os.getuid())})
        same_frames(out, ref, 6)
        assert max(slaves_in(out)) == 6, f"the job after scaling had {slaves_in(out)} slaves"
        print("docker: 4. scaled to 6 slaves: the client service's job ran on 6, byte-identical, into ./out")

        # The image leaves OpenImageIO out: EXR output says what it needs, and writes nothing.
        r = compose("run", "--rm", "client", "vrc", "orbit", "cranium/cranium.nhdr", "--master", "tcp://master:5555",
                    "--frames", "1", "--exr", "--out", f"/out/{OUT_NAME}-exr", check=False)
        assert r.returncode != 0 and "libopenimageio" in r.stderr and not (src / "out" / f"{OUT_NAME}-exr").exists(), \
            f"--exr without OpenImageIO ({r.returncode}):\n{r.stderr}"
        print("docker: without OpenImageIO in the image, --exr says what it needs")
    finally:
        compose("down", "--remove-orphans", "--timeout", "5", check=False)
        shutil.rmtree(src / "out" / OUT_NAME, ignore_errors=True)


def main():
    src, build = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
    if os.environ.get("VRC_DOCKER_TEST") == "0":
        print("docker: skipped: VRC_DOCKER_TEST=0")
        return SKIP
    if not (src / "data/cranium/cranium.nhdr").exists():
        print("docker: skipped: the sample CT is missing (run scripts/prepare-data)")
        return SKIP
    if not shutil.which("docker") or not shutil.which("docker-compose"):
        print("docker: skipped: no docker client or docker-compose (apt-get install docker.io docker-compose debootstrap)")
        return SKIP
    with tempfile.TemporaryDirectory(prefix="vrc-docker-") as w:
        work = Path(w)
        env = dict(os.environ)
        private = None
        if not engine_answers(env):
            private, why = start_private_engine(work)
            if not private:
                print(f"docker: skipped: {why}")
                return SKIP
            env = private[1]
        try:
            scenario(src, build, env, work)
        finally:
            if private:
                private[0].terminate()
                private[0].wait(timeout=30)
    return 0


if __name__ == "__main__":
    sys.exit(main())
