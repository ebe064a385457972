"""The pressure cycle of issue 14, step by step (docs/VALIDATION.md, "the
divergence radius as an option"): reads the frames of a dam-break run after
time T0 (written at every step by `mrmps resume DIR --set
time.frame_interval=1e-9`), takes each particle's pressure less its linear
trend over those frames, and prints per fluid region the mean standard
deviation of a particle's pressure and that of the region's mean pressure,
then the autocorrelation of the mean over the wall particles in P1's window.
Needs numpy and the mrmps Python package (crates/mrmps-py).
Usage: python validation/step_cycle.py DIR T0"""
import sys

import mrmps
import numpy as np

H, RHO, G = 0.6, 1000.0, 9.81  # the column height sets p* = p/(ρgH)
# (x0, x1, y0, y1) [m]: the corner, the wall above it, the floor upstream, the run-up.
REGIONS = [
    ("corner", 3.12, 3.22, 0.0, 0.1),
    ("along the wall", 3.12, 3.22, 0.1, 0.3),
    ("floor by the wall", 2.9, 3.12, 0.0, 0.15),
    ("floor, x 2.5-2.9", 2.5, 2.9, 0.0, 0.15),
    ("floor, x 1.5-2.5", 1.5, 2.5, 0.0, 0.15),
    ("run-up", 3.0, 3.22, 0.3, 0.6),
]
P1_WINDOW = (0.115, 0.205)  # P1: centred at y = 0.16 m, 90 mm across

run_dir, t0 = sys.argv[1], float(sys.argv[2])
frames = [f for f in mrmps.Run(run_dir).frames if f.time > t0 + 1e-12]
if len(frames) < 8:
    sys.exit(f"{len(frames)} frames after t = {t0}: write one at every step first")
pressure, pos, kind = [], None, None
for f in frames:
    order = np.argsort(np.asarray(f.id))  # particles are reordered in memory; ids are stable
    if pos is None:
        pos, kind = np.asarray(f.positions)[order, :2], np.asarray(f.kind)[order]
    pressure.append(np.asarray(f.pressure)[order] / (RHO * G * H))
p, t = np.array(pressure), np.array([f.time for f in frames])
trend = np.vstack([np.ones_like(t), t - t.mean()]).T
residual = p - trend @ np.linalg.lstsq(trend, p, rcond=None)[0]
print(f"{len(t)} frames, t = {t[0]:.4f}-{t[-1]:.4f} s")
print(f"{'fluid region':<20} {'particles':>9} {'sd of a particle':>17} {'sd of the mean':>15}")
fluid = kind == 0
for name, x0, x1, y0, y1 in REGIONS:
    box = fluid & (pos[:, 0] >= x0) & (pos[:, 0] < x1) & (pos[:, 1] >= y0) & (pos[:, 1] < y1)
    if box.any():
        sd, sd_mean = residual[:, box].std(0).mean(), residual[:, box].mean(1).std()
        print(f"{name:<20} {box.sum():>9} {sd:>17.3f} {sd_mean:>15.3f}")
wall = kind == 1
face = pos[wall, 0].max()
window = wall & (np.abs(pos[:, 0] - face) < 1e-6 + 0.3 * frames[0].spacing.min()) \
    & (pos[:, 1] >= P1_WINDOW[0]) & (pos[:, 1] <= P1_WINDOW[1])
signal = residual[:, window].mean(1)
signal -= signal.mean()
acf = [float(np.dot(signal[:-k], signal[k:]) / np.dot(signal, signal)) for k in range(1, 16)]
print(f"P1 window ({window.sum()} wall particles): sd {signal.std():.3f}")
print("autocorrelation at 1-15 steps:", " ".join(f"{a:.2f}" for a in acf))
