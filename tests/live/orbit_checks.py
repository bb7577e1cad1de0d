"""What the Python cluster tests share: `vrc render` of the CT orbit they
submit, and the check that an orbit's frames are byte-identical to it."""
import subprocess


def references(build, src, work, size, frames):
    """`vrc render` of the orbit's frames (the CT, ct-bone, azimuth 180, 5 degrees a frame) into work/reference."""
    out = work / "reference"
    subprocess.run([str(build / "client/vrc"), "render", str(src / "data/cranium/cranium.nhdr"), "--tf", "ct-bone",
                    "--size", size, "--azimuth", "180", "--frames", str(frames), "--step-deg", "5", "--out",
                    str(out)], check=True, capture_output=True)
    return out


def same_frames(out, ref, frames):
    wrong = [f for f in range(1, frames + 1)
             if (out / f"frame_{f:04d}.png").read_bytes() != (ref / f"frame_{f:04d}.png").read_bytes()]
    assert not wrong, f"{out}: frames {wrong} differ from vrc render"


def wait_for_frames(orbit, n):
    """Reads a background `vrc orbit`'s progress lines until frame n is written; returns the frames seen."""
    seen = 0
    while seen < n:
        line = orbit.stderr.readline()
        if not line:
            break
        seen += line.startswith("frame ")
    return seen
