"""P1 of noise-ensemble members (validation/noise_ensemble.sh) against the
Buchner (2002) experiment: every member's P1 smoothed over 0.1 t* (top) and
member 0's raw 2 ms samples (bottom), one colour per variant.
Needs numpy and matplotlib (a plotting aid for docs/VALIDATION.md, not part of
the tests).
Usage: python validation/ensemble_p1.py OUT.png LABEL=DIR_PREFIX ...
  e.g. python validation/ensemble_p1.py p1.png defaults=runs/noise_ensemble/def_60
  (members DIR_PREFIX_e0, _e1, ...). XMAX= the end of the time axis in t*
  (default 6.5)."""
import csv
import glob
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

H = 0.6  # column height [m]: t* = t √(g/H), p* = p/(ρgH)
T_STAR, P_SCALE = math.sqrt(9.81 / H), 1000 * 9.81 * H
here = os.path.dirname(os.path.abspath(__file__))
exp = np.loadtxt(os.path.join(here, "data", "buchner2002_exp_P1.csv"), delimiter=",", skiprows=2)

fig, ax = plt.subplots(2, 1, figsize=(10, 8))
for a in ax:
    a.plot(exp[:, 0], exp[:, 1], "k-", lw=1.5, label="Buchner 2002")
for colour, arg in zip(plt.rcParams["axes.prop_cycle"].by_key()["color"], sys.argv[2:]):
    label, prefix = arg.split("=", 1)
    members = sorted(glob.glob(prefix + "_e*/timeseries.csv"))
    for k, f in enumerate(members):
        rows = list(csv.DictReader(open(f)))
        t = np.array([float(r["t"]) * T_STAR for r in rows])
        p = np.array([float(r["P1"]) / P_SCALE for r in rows])
        width = max(1, int(round(0.1 / (t[2] - t[1]))))
        smooth = np.convolve(p, np.ones(width) / width, mode="same")
        ax[0].plot(t, smooth, color=colour, lw=0.7,
                   label=f"{label} ({len(members)} member{'' if len(members) == 1 else 's'})" if k == 0 else None)
        if k == 0:
            ax[1].plot(t, p, color=colour, lw=0.5, label=f"{label}, member 0")
for a in ax:
    a.set_xlim(2, float(os.environ.get("XMAX", "6.5")))
    a.set_ylim(-0.2, 1.2)
    a.set_xlabel("t √(g/H)")
    a.set_ylabel("p / (ρgH)")
    a.grid(alpha=0.3)
    a.legend(loc="upper left")
ax[0].set_title("P1 smoothed over 0.1 t*")
ax[1].set_title("P1 raw (2 ms samples)")
plt.tight_layout()
plt.savefig(sys.argv[1], dpi=90)
