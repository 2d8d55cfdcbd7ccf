# usage: python3 scripts/curtain_stats.py <run dir, e.g. out/kegon> [frame index ...]
"""Shape of the falling curtain in a run's frames (vtk/stream_K.vtu + vtk/curtain_K.vtu, read
with meshio): per 10 m band of height, the mass-weighted width across the fall (x, 5th to 95th
percentile), the depth away from the cliff (y, 5th-95th) and the mass; and the largest vertical
gap without water between the lip and the basin."""
import sys, glob, os
import numpy as np
import meshio

def load(path):
    if not os.path.exists(path):
        return np.zeros((0, 3)), np.zeros(0)
    try:
        m = meshio.read(path)
    except Exception:
        return np.zeros((0, 3)), np.zeros(0)
    p = np.asarray(m.points, dtype=float)
    mass = m.point_data.get('mass')
    mass = np.ones(len(p)) if mass is None else np.asarray(mass, dtype=float).ravel()
    return p, mass

def wpct(x, w, q):
    o = np.argsort(x)
    c = np.cumsum(w[o]); c /= c[-1]
    return np.interp(q, c, x[o])

def frame(run, k, band=10.0):
    ps, ms = load(f'{run}/vtk/stream_{k:06d}.vtu')
    pc, mc = load(f'{run}/vtk/curtain_{k:06d}.vtu')
    p = np.vstack([ps, pc]); m = np.concatenate([ms, mc])
    if len(p) == 0:
        return None
    z = p[:, 2]
    top = ps[:, 2].max() if len(ps) else z.max()
    rows = []
    for z0 in np.arange(0.0, top, band):
        s = (z >= z0) & (z < z0 + band)
        if s.sum() < 20:
            rows.append((z0, 0, float('nan'), float('nan'), 0.0)); continue
        x, y, w = p[s, 0], p[s, 1], m[s]
        rows.append((z0, int(s.sum()), wpct(x, w, 0.95) - wpct(x, w, 0.05),
                     wpct(y, w, 0.95) - wpct(y, w, 0.05), float(w.sum())))
    zs = np.sort(z[(z > 0.0) & (z <= top)])
    gap = float(np.max(np.diff(zs))) if len(zs) > 1 else float('nan')
    return rows, gap

if __name__ == '__main__':
    run = sys.argv[1]
    ks = [int(a) for a in sys.argv[2:]] or [len(glob.glob(f'{run}/vtk/curtain_*.vtu')) - 2]
    for k in ks:
        r = frame(run, k)
        if r is None:
            print(f'frame {k}: no water'); continue
        rows, gap = r
        print(f'frame {k}: largest vertical gap {gap:.2f} m')
        print('  z band (m) | points | width x 5-95 % (m) | depth y 5-95 % (m) | mass (kg)')
        for z0, n, wx, wy, mass in rows:
            print(f'  {z0:5.0f}-{z0+10:<5.0f}| {n:6d} | {wx:8.2f} | {wy:8.2f} | {mass:10.1f}')
