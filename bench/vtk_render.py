#!/usr/bin/python3
"""Baseline renderer for the vrc benchmark: VTK 9's CPU ray caster.

Renders a NRRD volume with vtkFixedPointVolumeRayCastMapper using the same
transfer function, camera, image size, sample step and shading parameters
as `vrc render`, times renderWindow.Render() over several frames and prints
one JSON line on stdout:

  {"renderer":"vtk","threads":N,"shading":bool,"width":W,"height":H,
   "frames":K,"median_s":..,"min_s":.., ...extra diagnostic keys...}

The first render is a warm-up (it also computes VTK's gradient table and
space-leaping structure) and is reported separately as "warmup_s", never in
the statistics.  Run it under a display, e.g.

  xvfb-run -a -s "-screen 0 1280x1024x24" /usr/bin/python3 bench/vtk_render.py \
      --volume data/cranium/cranium.nhdr --tf configs/presets/ct-bone.json \
      --size 512x512 --eye 122,-278,80 --center 122,122,80 --up 0,0,1 \
      --fov 30 --step 0.4785 --shading on --threads 1 --frames 3

Use Debian's /usr/bin/python3: python3-vtk9 and python3-numpy are installed
for it, not for other interpreters that may come first on PATH.
"""

import argparse
import json
import os
import resource
import statistics
import sys
import time


# ---------------------------------------------------------------- NRRD

NRRD_TYPES = {
    # canonical name -> numpy dtype char, plus the aliases NRRD allows
    "int8": "i1", "signed char": "i1", "int8_t": "i1",
    "uint8": "u1", "uchar": "u1", "unsigned char": "u1", "uint8_t": "u1",
    "int16": "i2", "short": "i2", "short int": "i2", "signed short": "i2",
    "signed short int": "i2", "int16_t": "i2",
    "uint16": "u2", "ushort": "u2", "unsigned short": "u2",
    "unsigned short int": "u2", "uint16_t": "u2",
    "int32": "i4", "int": "i4", "signed int": "i4", "int32_t": "i4",
    "uint32": "u4", "uint": "u4", "unsigned int": "u4", "uint32_t": "u4",
    "float": "f4", "double": "f8",
}


def read_nrrd(path):
    """Read a NRRD file (detached .nhdr or attached .nrrd), raw encoding only.

    Returns (array shaped (sz, sy, sx), spacing (sx, sy, sz)).
    """
    import numpy as np

    with open(path, "rb") as f:
        raw = f.read()
    magic_end = raw.find(b"\n")
    if not raw.startswith(b"NRRD"):
        raise SystemExit(f"{path}: not a NRRD file (no NRRD magic)")
    # Header ends at the first empty line (or at EOF for a detached header).
    pos = magic_end + 1
    fields = {}
    header_end = len(raw)
    while pos < len(raw):
        nl = raw.find(b"\n", pos)
        if nl < 0:
            nl = len(raw)
        line = raw[pos:nl].decode("latin-1").rstrip("\r")
        pos = nl + 1
        if line == "":
            header_end = pos
            break
        if line.startswith("#"):
            continue
        if ":=" in line:  # key/value pair, not a field
            continue
        if ":" not in line:
            raise SystemExit(f"{path}: bad header line {line!r}")
        key, value = line.split(":", 1)
        fields[key.strip().lower()] = value.strip()
    else:
        header_end = len(raw)

    def need(key):
        if key not in fields:
            raise SystemExit(f"{path}: header lacks '{key}'")
        return fields[key]

    typ = need("type").lower()
    if typ not in NRRD_TYPES:
        raise SystemExit(f"{path}: unsupported type {typ!r}")
    dim = int(need("dimension"))
    sizes = [int(s) for s in need("sizes").split()]
    if dim != 3 or len(sizes) != 3:
        raise SystemExit(f"{path}: need a 3-D volume, got sizes {sizes}")
    encoding = need("encoding").lower()
    if encoding != "raw":
        raise SystemExit(f"{path}: only 'encoding: raw' is supported, got {encoding!r}")
    endian = fields.get("endian", "little").lower()

    if "spacings" in fields:
        spacing = [float(s) for s in fields["spacings"].split()]
    elif "space directions" in fields:
        spacing = []
        for vec in fields["space directions"].replace(")", "").split("("):
            vec = vec.strip()
            if vec:
                comps = [float(c) for c in vec.split(",")]
                spacing.append(sum(c * c for c in comps) ** 0.5)
    else:
        spacing = [1.0, 1.0, 1.0]
    if len(spacing) != 3:
        raise SystemExit(f"{path}: need 3 spacings, got {spacing}")

    dtype = np.dtype(NRRD_TYPES[typ])
    if dtype.itemsize > 1:
        dtype = dtype.newbyteorder("<" if endian == "little" else ">")
    count = sizes[0] * sizes[1] * sizes[2]
    byte_skip = int(fields.get("byte skip", "0"))
    line_skip = int(fields.get("line skip", "0"))

    data_file = fields.get("data file", fields.get("datafile"))
    if data_file:
        if data_file.startswith("LIST") or "%" in data_file:
            raise SystemExit(f"{path}: multi-file 'data file' forms are not supported")
        data_path = data_file
        if not os.path.isabs(data_path):
            data_path = os.path.join(os.path.dirname(os.path.abspath(path)), data_path)
        with open(data_path, "rb") as f:
            blob = f.read()
        offset = 0
    else:
        blob = raw
        offset = header_end
    for _ in range(line_skip):
        offset = blob.index(b"\n", offset) + 1
    if byte_skip == -1:  # data is at the end of the file
        offset = len(blob) - count * dtype.itemsize
    else:
        offset += byte_skip
    nbytes = count * dtype.itemsize
    if len(blob) - offset < nbytes:
        raise SystemExit(f"{path}: data has {len(blob) - offset} bytes, need {nbytes}")
    arr = np.frombuffer(blob, dtype=dtype, count=count, offset=offset)
    arr = arr.astype(dtype.newbyteorder("="), copy=False)  # native order for VTK
    return arr.reshape(sizes[2], sizes[1], sizes[0]), spacing


# ---------------------------------------------------------------- args

def triple(text):
    parts = [float(p) for p in text.split(",")]
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected x,y,z, got {text!r}")
    return parts


def size_arg(text):
    try:
        w, h = text.lower().split("x")
        w, h = int(w), int(h)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, got {text!r}")
    if w <= 0 or h <= 0:
        raise argparse.ArgumentTypeError(f"expected positive WxH, got {text!r}")
    return w, h


def on_off(text):
    t = text.lower()
    if t in ("on", "true", "1", "yes"):
        return True
    if t in ("off", "false", "0", "no"):
        return False
    raise argparse.ArgumentTypeError(f"expected on|off, got {text!r}")


def parse_args(argv):
    # "--eye -277,122,80" would make argparse read "-277,..." as an option:
    # glue coordinate values to their option ("--eye=-277,...").
    glued, i = [], 0
    while i < len(argv):
        if argv[i] in ("--eye", "--center", "--up") and i + 1 < len(argv):
            glued.append(argv[i] + "=" + argv[i + 1])
            i += 2
        else:
            glued.append(argv[i])
            i += 1
    argv = glued
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--volume", required=True, help="NRRD header (.nhdr/.nrrd), raw encoding")
    p.add_argument("--tf", required=True, help="vrc transfer-function JSON")
    p.add_argument("--size", type=size_arg, default=(512, 512), help="WxH (default 512x512)")
    p.add_argument("--eye", type=triple, required=True, help="camera position x,y,z (mm)")
    p.add_argument("--center", type=triple, required=True, help="focal point x,y,z (mm)")
    p.add_argument("--up", type=triple, default=[0.0, 0.0, 1.0], help="view up x,y,z")
    p.add_argument("--fov", type=float, default=30.0, help="vertical field of view, degrees")
    p.add_argument("--step", type=float, required=True, help="sample distance along the ray, mm")
    p.add_argument("--shading", type=on_off, default=True, help="on|off")
    p.add_argument("--ambient", type=float, default=0.1)
    p.add_argument("--diffuse", type=float, default=0.7)
    p.add_argument("--specular", type=float, default=0.2)
    p.add_argument("--shininess", type=float, default=10.0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--frames", type=int, default=3, help="timed renders after one warm-up")
    p.add_argument("--out", help="save the last frame as PNG")
    a = p.parse_args(argv)
    if a.threads < 1:
        p.error("--threads must be >= 1")
    if a.frames < 1:
        p.error("--frames must be >= 1")
    if a.step <= 0:
        p.error("--step must be > 0")
    return a


def load_tf(path):
    with open(path) as f:
        tf = json.load(f)
    blend = tf.get("blend", "composite")
    if blend not in ("composite", "mip"):
        raise SystemExit(f"{path}: blend must be composite or mip, got {blend!r}")
    color = tf.get("color") or []
    opacity = tf.get("opacity") or []
    if not color or not opacity:
        raise SystemExit(f"{path}: needs non-empty 'color' and 'opacity'")
    for pt in color:
        if len(pt) != 4:
            raise SystemExit(f"{path}: colour point {pt} is not [value, r, g, b]")
    for pt in opacity:
        if len(pt) != 2:
            raise SystemExit(f"{path}: opacity point {pt} is not [value, alpha]")
    unit = float(tf.get("unit_length", 1.0))
    if unit <= 0:
        raise SystemExit(f"{path}: unit_length must be > 0")
    return blend, unit, color, opacity


# ---------------------------------------------------------------- render

def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)

    # Mesa's llvmpipe (used under Xvfb) rasterises with its own threads; it
    # only draws one textured quad per frame here, but keep it within the
    # thread budget we are measuring.
    os.environ.setdefault("LP_NUM_THREADS", str(a.threads))

    import numpy as np  # noqa: F401  (read_nrrd needs it; fail early)
    import vtk
    from vtk.util import numpy_support

    blend, unit_length, color_pts, opacity_pts = load_tf(a.tf)
    vox, spacing = read_nrrd(a.volume)

    # Thread budget: mapper threader, VTK's global cap, and the SMP backend.
    vtk.vtkMultiThreader.SetGlobalMaximumNumberOfThreads(a.threads)
    vtk.vtkMultiThreader.SetGlobalDefaultNumberOfThreads(a.threads)
    if hasattr(vtk, "vtkSMPTools"):
        vtk.vtkSMPTools.Initialize(a.threads)

    image = vtk.vtkImageData()
    nz, ny, nx = vox.shape
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(*spacing)
    image.SetOrigin(0.0, 0.0, 0.0)
    scalars = numpy_support.numpy_to_vtk(vox.ravel(order="C"), deep=True)
    scalars.SetName("scalars")
    image.GetPointData().SetScalars(scalars)
    del vox

    ctf = vtk.vtkColorTransferFunction()
    for v, r, g, b in color_pts:
        ctf.AddRGBPoint(float(v), float(r), float(g), float(b))
    otf = vtk.vtkPiecewiseFunction()
    for v, alpha in opacity_pts:
        otf.AddPoint(float(v), float(alpha))

    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(unit_length)
    prop.SetInterpolationTypeToLinear()
    prop.SetAmbient(a.ambient)
    prop.SetDiffuse(a.diffuse)
    prop.SetSpecular(a.specular)
    prop.SetSpecularPower(a.shininess)
    if a.shading:
        prop.ShadeOn()
    else:
        prop.ShadeOff()

    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    if blend == "mip":
        mapper.SetBlendModeToMaximumIntensity()
    else:
        mapper.SetBlendModeToComposite()
    # Fixed sampling: no frame-rate driven coarsening of the ray step or of
    # the image (AutoAdjust off also means InteractiveSampleDistance is never
    # used), no snapping of the step to the voxel spacing.
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetLockSampleDistanceToInputSpacing(0)
    mapper.SetSampleDistance(a.step)
    mapper.SetInteractiveSampleDistance(a.step)
    mapper.SetImageSampleDistance(1.0)
    mapper.SetMinimumImageSampleDistance(1.0)
    mapper.SetMaximumImageSampleDistance(1.0)
    mapper.SetIntermixIntersectingGeometry(0)  # no z-buffer read-back
    if hasattr(mapper, "SetNumberOfThreads"):
        mapper.SetNumberOfThreads(a.threads)

    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    ren = vtk.vtkRenderer()
    ren.SetBackground(0.0, 0.0, 0.0)
    ren.AddVolume(volume)
    # No lights added: the renderer creates its default headlight (a white
    # light at the camera pointing at the focal point).

    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(*a.size)
    win.SetMultiSamples(0)
    win.SetDesiredUpdateRate(0.0001)  # "still" render (irrelevant with AutoAdjust off)
    win.AddRenderer(ren)

    cam = ren.GetActiveCamera()
    cam.SetParallelProjection(0)
    cam.SetUseHorizontalViewAngle(0)
    cam.SetPosition(*a.eye)
    cam.SetFocalPoint(*a.center)
    cam.SetViewUp(*a.up)
    cam.SetViewAngle(a.fov)
    cam.OrthogonalizeViewUp()
    ren.ResetCameraClippingRange()

    def render_once():
        cam.Modified()
        volume.Modified()
        t0 = time.perf_counter()
        win.Render()
        return time.perf_counter() - t0

    warmup_s = render_once()  # gradients, min-max volume, tables: not counted
    ru0 = resource.getrusage(resource.RUSAGE_SELF)
    times = [render_once() for _ in range(a.frames)]
    ru1 = resource.getrusage(resource.RUSAGE_SELF)
    cpu_s = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)

    if a.out:
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(win)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.Update()
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(a.out)
        writer.SetInputConnection(grab.GetOutputPort())
        writer.Write()

    result = {
        "renderer": "vtk",
        "threads": a.threads,
        "shading": a.shading,
        "width": a.size[0],
        "height": a.size[1],
        "frames": a.frames,
        "median_s": statistics.median(times),
        "min_s": min(times),
        # diagnostics
        "times_s": times,
        "warmup_s": warmup_s,
        "cpu_s_per_frame": cpu_s / a.frames,
        "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "mapper_threads": mapper.GetNumberOfThreads() if hasattr(mapper, "GetNumberOfThreads") else None,
        "sample_distance_mm": mapper.GetSampleDistance(),
        "image_sample_distance": mapper.GetImageSampleDistance(),
        "blend": blend,
        "vtk_version": vtk.vtkVersion.GetVTKVersion(),
    }
    sys.stdout.write(json.dumps(result) + "\n")
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
