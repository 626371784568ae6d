#!/usr/bin/python3
"""classify-bonds against problem size: square plates of about 1e4, 1e5 and 1e6 bonds.

Prints per size the bonds, the wall time and peak memory of classify-bonds (from GNU time), the
cost per bond and its ratio to the smallest size (flat means linear growth). The meshes are
made by the real stages first (not timed). Run through `make bench`.
"""
import json, os, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.environ.get("STAGE_BIN", os.path.join(ROOT, "target", "release"))
OUT = os.path.join(ROOT, "build", "bench")

def scene(h, blocks):
    return {
        "name": f"bench-{h}", "note": "benchmark plate", "dimension": 2, "plane": "stress", "thickness": 1.0,
        "materials": {"rock": {"density": 2400.0, "intra": {"E": 6e10, "beta": 1.002}, "inter": {"E": 4e10, "B": 1.0001}}},
        "bodies": [{"name": "plate", "polygon": [[0, 0], [1, 0], [1, 1], [0, 1]], "material": "rock",
                    "mesh_size": h, "blocks": {"count": blocks, "seed": 1}}],
    }

def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)

def main():
    os.makedirs(OUT, exist_ok=True)
    rows = []
    # Bonds of a Frontal-Delaunay triangle mesh of the unit square: about 3.5 / h^2.
    for target, blocks in [(1e4, 100), (1e5, 400), (1e6, 1000)]:
        h = (3.5 / target) ** 0.5
        d = os.path.join(OUT, f"{int(target)}")
        os.makedirs(d, exist_ok=True)
        sc = os.path.join(d, "scene.json")
        with open(sc, "w") as f:
            json.dump(scene(round(h, 6), blocks), f)
        run([f"{BIN}/voronoi-gen", sc, "-o", f"{d}/blocks.json", "--quiet"])
        t = time.time()
        run([f"{BIN}/dvib-mesh", sc, "-o", f"{d}/mesh.msh", "--quiet"])
        mesh_s = time.time() - t
        res = subprocess.run(["/usr/bin/time", "-f", "%e %M", f"{BIN}/classify-bonds", sc, f"{d}/mesh.msh",
                              f"{d}/blocks.json", "-o", f"{d}/model.msh", "--quiet"],
                             check=True, capture_output=True, text=True)
        wall, kib = res.stderr.strip().splitlines()[-1].split()
        summary = json.load(open(f"{d}/model.json"))
        bonds = summary["bonds"]["total"]
        rows.append((bonds, summary["nodes"], float(wall), int(kib) * 1024, mesh_s))
    base = rows[0][2] / rows[0][0]
    print(f"{'bonds':>9} {'nodes':>8} {'wall s':>7} {'peak MB':>8} {'B/bond':>7} {'ns/bond':>8} {'vs 1st':>6} {'gmsh s':>7}")
    for bonds, nodes, wall, peak, mesh_s in rows:
        per = wall / bonds
        print(f"{bonds:>9} {nodes:>8} {wall:>7.2f} {peak / 1e6:>8.1f} {peak / bonds:>7.0f} {per * 1e9:>8.0f} {per / base:>6.2f} {mesh_s:>7.2f}")

if __name__ == "__main__":
    sys.exit(main())
