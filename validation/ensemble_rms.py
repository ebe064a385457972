"""RMS difference of the smoothed P1 between dam-break runs, member by member
and between ensemble means (issue 14's "multi against single").

`mrmps validate DIR1 --compare DIR2` reports the RMS of DIR2's smoothed P1
minus DIR1's over t* in [2, 7] for one pair of runs. The flow is chaotic after
the first impact, so two runs that differ only in round-off already differ by
0.08-0.11 at H/d 120 (docs/VALIDATION.md). This script reads groups of runs
(each group one variant, its members differing in round-off, e.g. by
`time.courant` moved by 1e-5) and prints:
- the RMS between the members of each group (the round-off floor),
- the RMS between every member of the second group and every member of the
  first,
- the RMS between the two groups' mean curves.
The smoothing and the RMS are those of `mrmps validate`
(crates/mrmps-engine/src/validation/metrics.rs): a centred moving average
0.1 t* wide, and the RMS of the differences at the signal's own samples, with
the reference interpolated linearly. Standard library only.

Usage: python3 validation/ensemble_rms.py [--window A B] GROUP=RUN_DIR [GROUP=RUN_DIR ...]
  --window A B: the RMS window in t* (default 2 7, `mrmps validate`'s)
  e.g. python3 validation/ensemble_rms.py single=runs/s0 single=runs/s1 \\
           multi=runs/m0 multi=runs/m1
"""
import bisect
import csv
import math
import sys

H = 0.6  # column height [m]: t* = t √(g/H), p* = p/(ρgH)
T_STAR, P_SCALE = math.sqrt(9.81 / H), 1000 * 9.81 * H
WIDTH = 0.1  # the moving average's width in t* (SMOOTH_WIDTH in the engine)
WINDOW = (2.0, 7.0)  # the RMS window in t*


def load_p1(run):
    """(t*, p*) of P1 from RUN/timeseries.csv, finite samples only."""
    out = []
    with open(run + "/timeseries.csv") as f:
        for row in csv.DictReader(f):
            p = float(row["P1"])
            if math.isfinite(p):
                out.append((float(row["t"]) * T_STAR, p / P_SCALE))
    return out


def smooth(points, width=WIDTH):
    """Centred moving average: the mean of the values within width/2."""
    half = 0.5 * width * (1.0 + 1e-9)
    out, lo, hi = [], 0, 0
    for t, _ in points:
        while hi < len(points) and points[hi][0] <= t + half:
            hi += 1
        while points[lo][0] < t - half:
            lo += 1
        window = points[lo:hi]
        out.append((t, sum(v for _, v in window) / len(window)))
    return out


def interpolate(curve, times, t):
    """The curve's value at t, linear between samples; None outside it."""
    i = bisect.bisect_left(times, t)
    if i < len(times) and times[i] == t:
        return curve[i][1]
    if i == 0 or i == len(times):
        return None
    (t0, v0), (t1, v1) = curve[i - 1], curve[i]
    return v0 + (v1 - v0) * (t - t0) / (t1 - t0)


def rms(signal, reference, window):
    times = [t for t, _ in reference]
    diffs = []
    for t, v in signal:
        if window[0] <= t <= window[1]:
            r = interpolate(reference, times, t)
            if r is not None:
                diffs.append(v - r)
    if not diffs:
        raise SystemExit("no samples in t* [%g, %g]: are the runs long enough?" % tuple(window))
    return math.sqrt(sum(d * d for d in diffs) / len(diffs))


def mean_curve(curves):
    """The members' mean at the first member's sample times."""
    others = [(c, [t for t, _ in c]) for c in curves[1:]]
    out = []
    for t, v in curves[0]:
        values = [interpolate(c, times, t) for c, times in others]
        if all(x is not None for x in values):
            out.append((t, (v + sum(values)) / len(curves)))
    return out


def main(args):
    window = WINDOW
    if args[:1] == ["--window"]:
        if len(args) < 3:
            raise SystemExit(__doc__)
        window = (float(args[1]), float(args[2]))
        args = args[3:]
    if not args or any("=" not in a for a in args):
        raise SystemExit(__doc__)
    groups = {}
    for arg in args:
        name, run = arg.split("=", 1)
        groups.setdefault(name, []).append((run, smooth(load_p1(run))))
    names = list(groups)
    print("RMS of the smoothed P1, t* in [%g, %g], in rho g H" % window)
    for name in names:
        members = groups[name]
        for i in range(len(members)):
            for j in range(i + 1, len(members)):
                print("  %s: %s against %s: %.4f" % (
                    name, members[j][0], members[i][0], rms(members[j][1], members[i][1], window)))
    if len(names) == 2:
        first, second = groups[names[0]], groups[names[1]]
        for run_b, curve_b in second:
            for run_a, curve_a in first:
                print("  %s against %s: %.4f" % (run_b, run_a, rms(curve_b, curve_a, window)))
        mean_a = mean_curve([c for _, c in first])
        mean_b = mean_curve([c for _, c in second])
        print("  mean of %s (%d) against mean of %s (%d): %.4f" % (
            names[1], len(second), names[0], len(first), rms(mean_b, mean_a, window)))


if __name__ == "__main__":
    main(sys.argv[1:])
