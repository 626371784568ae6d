#!/usr/bin/python3
"""Convert the frames of a dynamic.msh (or static.msh) to one VTU per frame and a .pvd series
for ParaView, with meshio (Debian's python3-meshio).

meshio keeps only the last time step of each field, so the data blocks are read here, frame by
frame, and meshio writes each frame's VTU (cells: the triangles/quadrangles; bonds as lines).

    msh_to_vtu.py dynamic.msh OUT_DIR
"""
import os, sys
import numpy as np
import meshio

def data_blocks(path):
    """Yield (section, name, time, step, components, tags, values) for every data block."""
    with open(path) as f:
        for line in f:
            s = line.strip()
            if s not in ("$NodeData", "$ElementData"):
                continue
            section = s[1:]
            n = int(f.readline()); name = f.readline().strip().strip('"')
            for _ in range(n - 1): f.readline()
            n = int(f.readline()); time = float(f.readline())
            for _ in range(n - 1): f.readline()
            n = int(f.readline()); ints = [int(f.readline()) for _ in range(n)]
            step, comps, count = ints[0], ints[1], ints[2]
            rows = np.loadtxt(f, max_rows=count, ndmin=2)
            yield section, name, time, step, comps, rows[:, 0].astype(int), rows[:, 1:]

def main():
    src, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    mesh = meshio.read(src)
    # Element tags in file order, per meshio cell block (meshio keeps the file's block order).
    frames = {}
    for section, name, time, step, comps, tags, values in data_blocks(src):
        frames.setdefault(step, {"time": time, "NodeData": {}, "ElementData": {}})
        frames[step][section][name] = values
    names = []
    for step in sorted(frames):
        fr = frames[step]
        point_data = {k: v for k, v in fr["NodeData"].items()}
        cell_data = {}
        for k, v in fr["ElementData"].items():
            parts, start = [], 0
            for block in mesh.cells:
                parts.append(v[start:start + len(block.data)]); start += len(block.data)
            cell_data[k] = parts
        name = f"frame-{step:04d}.vtu"
        meshio.write(os.path.join(out, name), meshio.Mesh(mesh.points, mesh.cells, point_data=point_data, cell_data=cell_data))
        names.append((fr["time"], name))
    with open(os.path.join(out, "frames.pvd"), "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n')
        for t, name in names:
            f.write(f'<DataSet timestep="{t!r}" file="{name}"/>\n')
        f.write("</Collection>\n</VTKFile>\n")
    print(f"msh_to_vtu: {len(names)} frames in {out}/frames.pvd")

if __name__ == "__main__":
    main()
