#!/usr/bin/python3
"""ParaView opens a run's time series (scripts/paraview_view.py under pvbatch, headless in
Xvfb): the tiny hopper's discharge through 5 diameters with snapshots every 0.05 s. ParaView
must find every snapshot at its simulated time (the .pvd's), colour the particles by speed
over the range of the snapshot it draws (the speeds in that .vtp, read by VTK, to 1e-8) and
the force chains by normal force (likewise), and write the picture at the size asked, with
the particles and the chains in it (pixels of both colour maps).
Usage: paraview_script.py FACET SOURCE_DIR SCRATCH_DIR"""
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy

facet, src, scratch = sys.argv[1:4]
out = os.path.join(scratch, "paraview_script")
subprocess.run([facet, "run", os.path.join(src, "tests/data/ensemble_hopper.toml"), "--out", out,
                "--replace", "--quiet", "--threads", "1", "--set", "hopper.orifice=0.05",
                "--set", "output.vtk=true", "--set", "output.snapshot_interval=0.05"],
               check=True)
png = os.path.join(out, "paraview.png")
cmd = ["xvfb-run", "-a", "pvbatch", os.path.join(src, "scripts/paraview_view.py"), out,
       "--screenshot", png, "--time", "0.3", "--size", "640x360"]
p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
for attempt in (2, 3):
    if p.returncode == 0:
        break
    # pvbatch's first start on a fresh machine aborted once here (before reading anything),
    # and under the parallel suite on a loaded machine it failed twice in a session (passing
    # alone): up to three tries, each failure said aloud with pvbatch's last words.
    print(f"paraview_script.py: pvbatch exit {p.returncode} ({p.stderr[-300:].strip()}); "
          f"try {attempt} of 3", file=sys.stderr)
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
failures = []
if p.returncode != 0:
    failures.append(f"pvbatch exit {p.returncode}: {p.stderr[-2000:]}")
said = p.stdout
print(said)

sets = ET.parse(os.path.join(out, "particles.pvd")).getroot().find("Collection").findall("DataSet")
times = [float(d.get("timestep")) for d in sets]
m = re.search(r"(\d+) snapshots, t = (\S+) to (\S+) s", said)
if not m or int(m.group(1)) != len(times) or abs(float(m.group(3)) - times[-1]) > 1e-5 * times[-1]:
    failures.append(f"ParaView's snapshots ({m and m.groups()}) are not the .pvd's {len(times)} "
                    f"from {times[0]} to {times[-1]} s")
m = re.search(r"t = (\S+) s: speed (\S+) to (\S+) m/s, normal force (\S+) to (\S+) N", said)
if not m:
    failures.append("no drawn time with the speed and normal force ranges in the output")
else:
    t = float(m.group(1))
    k = min(range(len(times)), key=lambda i: abs(times[i] - t))
    if abs(times[k] - 0.3) > 0.026:
        failures.append(f"drew t = {t} s, not the snapshot nearest 0.3 s")

    def cells(name, array):
        r = vtk.vtkXMLPolyDataReader()
        r.SetFileName(os.path.join(out, name))
        r.Update()
        return vtk_to_numpy(r.GetOutput().GetCellData().GetArray(array))

    file = sets[k].get("file")
    speed = cells(file, "speed")
    force = cells(file.replace(".vtp", "_contacts.vtp"), "normal_force")
    for what, got, want in (("speed", (m.group(2), m.group(3)), (speed.min(), speed.max())),
                            ("normal force", (m.group(4), m.group(5)), (force.min(), force.max()))):
        if any(abs(float(g) - w) > 1e-8 * max(1.0, abs(w)) for g, w in zip(got, want)):
            failures.append(f"{what}: ParaView's range {got}, the file's {want}")

r = vtk.vtkPNGReader()
r.SetFileName(png)
r.Update()
img = r.GetOutput()
if img.GetDimensions()[:2] != (640, 360):
    failures.append(f"{png}: {img.GetDimensions()[:2]} px, asked 640x360")
else:
    rgb = vtk_to_numpy(img.GetPointData().GetScalars())[:, :3].astype(int)
    drawn = rgb[(rgb < 235).any(axis=1)]
    # The half-transparent particles (viridis over white) and the chains (inferno): many
    # colours, and a fair part of the frame drawn.
    colours = len({tuple(c // 8) for c in drawn})
    if len(drawn) < 0.03 * len(rgb) or colours < 20:
        failures.append(f"{png}: {len(drawn)} drawn pixels of {len(rgb)}, {colours} colours")
if failures:
    print("paraview_script.py: FAILED:\n  " + "\n  ".join(failures), file=sys.stderr)
    sys.exit(1)
print(f"paraview_script.py: ParaView read {len(times)} snapshots at their times and coloured "
      "them over the files' own ranges")
