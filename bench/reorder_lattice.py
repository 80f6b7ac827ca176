#!/usr/bin/env python3
"""Write the spheres of a settle-benchmark lattice (gen_lattice.py's .xyz) in another order.

The bed and every sphere stay the same; only the order of the lines changes, and with it the
order of the engine's columns. gen_lattice.py writes x fastest, then y, then the layer, so a
sphere's neighbour in the layer above lies a whole layer of spheres further on. The orders here
bring it close:
  zfast     the layer fastest, then y, then x (a column of the bed after another)
  slab:W    slabs W lattice columns wide in x; in a slab x fastest, then the layer, then y
  morton    the Morton (Z-order) code of the centre, 10 bits an axis
Used to measure whether the cost per particle-step depends on where the neighbours' data lie
(README, Engine, Speed, thirteenth session).

Usage: reorder_lattice.py IN.xyz OUT.xyz zfast|slab:W|morton
"""
import os
import sys

from gen_lattice import A, HZ  # the lattice spacing in a layer and the layer pitch


def spread10(v):
    """The 10 low bits of v, two zero bits after each (the Morton interleave)."""
    v &= 0x3FF
    v = (v | (v << 16)) & 0x30000FF
    v = (v | (v << 8)) & 0x300F00F
    v = (v | (v << 4)) & 0x30C30C3
    v = (v | (v << 2)) & 0x9249249
    return v


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    src, dst, mode = argv[1], argv[2], argv[3]
    with open(src) as f:
        header = f.readline()
        lines = [l for l in f if l.strip()]
    pts = [tuple(float(t) for t in l.split()[:3]) for l in lines]
    if len(pts) != int(header.split()[0]):
        sys.exit(f"{src}: the header gives {header.split()[0]} spheres, the file holds {len(pts)}")
    z0 = min(p[2] for p in pts)
    # Lattice column and row: even layers sit at (i + 1/2) A, odd ones half a spacing further
    # (i + 1) A, both plus a small jitter; floor(x / A - 1/4) gives i for both.
    cell = [(int(p[0] / A - 0.25), int(p[1] / A - 0.25), int(round((p[2] - z0) / HZ))) for p in pts]
    if mode == "zfast":
        key = lambda i: (cell[i][0], cell[i][1], cell[i][2])
    elif mode.startswith("slab:"):
        try:
            w = int(mode[5:])
        except ValueError:
            w = 0
        if w < 1:
            sys.exit(f"mode {mode}: the slab width W must be an integer >= 1")
        key = lambda i: (cell[i][0] // w, cell[i][1], cell[i][2], cell[i][0] % w)
    elif mode == "morton":
        lo = [min(p[k] for p in pts) for k in range(3)]
        span = max(max(p[k] for p in pts) - lo[k] for k in range(3)) or 1.0
        q = [[int((p[k] - lo[k]) / span * 1023) for k in range(3)] for p in pts]
        key = lambda i: spread10(q[i][0]) | (spread10(q[i][1]) << 1) | (spread10(q[i][2]) << 2)
    else:
        sys.exit(f"mode {mode}: allowed are zfast, slab:W (W >= 1) and morton")
    order = sorted(range(len(pts)), key=key)
    tmp = dst + ".tmp"
    with open(tmp, "w") as g:
        g.write(header)
        g.writelines(lines[i] for i in order)
    os.replace(tmp, dst)  # atomic: a reader never sees half a file


if __name__ == "__main__":
    main(sys.argv)
