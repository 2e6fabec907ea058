#!/usr/bin/env python3
"""bobsim draw's SVG read as SVG: its own coordinates, not the data given to gnuplot.

The picture of tests/models/kinem_single_pivot.yaml at sag is parsed with an XML parser
(xml.etree). The transform from model metres to SVG units is worked out from the SVG
itself: the axes' tick marks and their labels give x_svg = ax x + bx and y_svg = ay y + by
by least squares (the residual of each tick under 0.01 SVG unit, the labels' own
rounding), and the drawing must have equal scales (ax = -ay: `set size ratio -1`). Through
that transform every drawn element is checked against independent numbers:

- the states: the first row of `bobsim simulate --states` (the run starts from the same
  static equilibrium draw shows): the joints drawn are exactly the points that two bodies
  share (from the model file's body lists), at their positions; every body's outline is
  the segments the model file defines (bar, closed triangle, lines from the first point;
  a wheel's one spoke of its radius), vertex by vertex; each wheel a closed circle of its
  radius about its hub; the shock between its eyes;
- the chain: its upper run touches the chainring's and the cog's pitch circles at right
  angles to their radii, on the upper side; the circles about the bottom bracket and the
  rear hub with the pitch radii p / (2 sin(pi / N)) of 32 and 21 teeth (p = 12.7 mm);
- the kinematics (`bobsim kinematics --csv` at the sag length): the instant centre drawn
  is the kinematics' (frame-local) centre carried by the frame's pose from the states, and
  for this single pivot it is the main pivot P; the anti-squat line runs from the rear
  contact patch (under the rear hub, on the road) to the front axle's vertical at the
  height anti-squat x the centre of mass's height, the centre of mass from `bobsim info`'s
  masses and local centres carried by each body's pose from the states; and (the
  definition of anti-squat, docs/kinematics.md) it passes through the intersection of the
  drawn chain line with the drawn line from the rear axle to the instant centre;
- the road is y = 0.

Tolerance: 0.03 SVG units (about 0.07 mm here): gnuplot writes two decimals.
  tests/draw_svg.py BOBSIM
"""
import csv
import math
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import yaml

MODEL = "tests/models/kinem_single_pivot.yaml"
SVG = "{http://www.w3.org/2000/svg}"
XLINK = "{http://www.w3.org/1999/xlink}"
TOL = 0.03  # SVG units
passed = failed = 0


def check(cond, what):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print("FAIL: " + what)
    return cond


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("FAIL: %s: status %d: %s" % (" ".join(args), r.returncode,
                                                     r.stderr.strip()))
    return r.stdout


def subpaths(d):
    """The subpaths of an SVG path's d (gnuplot writes absolute M and L only)."""
    out = []
    for tok in re.findall(r"([ML])\s*([-\d.]+),([-\d.]+)", d):
        if tok[0] == "M":
            out.append([])
        out[-1].append((float(tok[1]), float(tok[2])))
    return out


def near(a, b, tol=TOL):
    return math.hypot(a[0] - b[0], a[1] - b[1]) <= tol


def main(bobsim, tmp):
    svg_path, states, kin = (os.path.join(tmp, n) for n in ("k.svg", "s.csv", "k.csv"))
    run([bobsim, "draw", MODEL, "--out", svg_path])
    run([bobsim, "simulate", MODEL, "--revolutions", "1", "--states", states])
    with open(MODEL) as f:
        model = yaml.safe_load(f)
    with open(states) as f:
        row = next(csv.DictReader(f))
    pt = {p: (float(row[p + "_x_m"]), float(row[p + "_y_m"])) for p in model["points"]}
    s_sag = float(row["shock_length_m"])
    run([bobsim, "kinematics", MODEL, "--from", "%.9f" % (s_sag - 5e-4), "--to",
         "%.9f" % (s_sag + 5e-4), "--points", "3", "--csv", kin])
    with open(kin) as f:
        krows = list(csv.DictReader(f))
    k = min(krows, key=lambda r: abs(float(r["s_m"]) - s_sag))
    check(abs(float(k["s_m"]) - s_sag) < 1e-6, "kinematics row at %s m" % k["s_m"])

    # ---- the SVG's own transform: tick marks and their labels ----
    root = ET.parse(svg_path).getroot()
    xt, yt = [], []
    for g in root.iter(SVG + "g"):
        kids = list(g)
        for a, b in zip(kids, kids[1:]):
            if a.tag != SVG + "path" or b.tag != SVG + "g" or b.find(SVG + "text") is None:
                continue
            label = (b.find(SVG + "text").text or "").strip()
            m = re.fullmatch(r"-?\d+(\.\d+)?", label)
            sp = subpaths(a.get("d", ""))
            if not m or not sp:
                continue
            (x0, y0), (x1, y1) = sp[0][0], sp[0][1]
            anchor = b.get("text-anchor")
            if anchor == "middle" and x0 == x1:
                xt.append((float(label), x0))
            elif anchor == "end" and y0 == y1:
                yt.append((float(label), y0))

    def fit(ticks):
        n = len(ticks)
        mv = sum(v for v, _ in ticks) / n
        mp = sum(p for _, p in ticks) / n
        a = sum((v - mv) * (p - mp) for v, p in ticks) / sum((v - mv) ** 2 for v, _ in ticks)
        b = mp - a * mv
        return a, b, max(abs(a * v + b - p) for v, p in ticks)

    if not check(len(xt) >= 3 and len(yt) >= 3, "%d x ticks, %d y ticks" % (len(xt), len(yt))):
        return
    ax, bx, rx = fit(xt)
    ay, by, ry = fit(yt)
    check(rx < 0.011 and ry < 0.011, "ticks off their line by %.3f / %.3f" % (rx, ry))
    check(ay < 0 < ax and abs(ax + ay) < 1e-3 * ax, "unequal scales: %.4f, %.4f per m" % (ax, ay))

    def to_svg(p):
        return (ax * p[0] + bx, ay * p[1] + by)

    # the plot border: the closed rectangle; the key's samples lie outside it
    border = None
    for path in root.iter(SVG + "path"):
        sp = subpaths(path.get("d", ""))
        if len(sp) == 1 and len(sp[0]) == 5 and "Z" in path.get("d", ""):
            xs, ys = [p[0] for p in sp[0]], [p[1] for p in sp[0]]
            border = (min(xs), min(ys), max(xs), max(ys))
    if not check(border is not None, "no plot border"):
        return

    def inside(p):
        return border[0] <= p[0] <= border[2] and border[1] <= p[1] <= border[3]

    # ---- the plot's elements, in draw's order: guides, bodies, wheels, springs, chain,
    # joints, instant centre, anti-squat line, road; the labelled ones by their key text
    plots = {}
    for g in root.iter(SVG + "g"):
        gid = g.get("id", "")
        if gid.startswith("gnuplot_plot_"):
            labels = [t.text.strip() for t in g.iter(SVG + "text") if t.text]
            lines = [s for p in g.iter(SVG + "path") for s in subpaths(p.get("d", ""))]
            lines = [s for s in lines if any(inside(q) for q in s)]
            marks = []
            for u in g.iter(SVG + "use"):
                m = re.match(r"translate\(([-\d.]+),([-\d.]+)\)", u.get("transform", ""))
                if m and inside((float(m.group(1)), float(m.group(2)))):
                    marks.append((float(m.group(1)), float(m.group(2))))
            plots[int(gid.rsplit("_", 1)[1])] = (labels, lines, marks)
    want = {2: model["name"], 7: "instant centre", 8: "anti-squat line", 9: "road"}
    for n, label in want.items():
        if not check(n in plots and plots[n][0] == [label], "plot %d should be '%s'" % (n, label)):
            return
    bodies, wheels, springs, chain = (plots[n][1] for n in (2, 3, 4, 5))
    joints = plots[6][2]
    ic_marks, antisquat, road = plots[7][2], plots[8][1], plots[9][1]

    # ---- joints: the points two or more bodies share, exactly those ----
    count = {}
    for b in model["bodies"].values():
        for p in b["points"]:
            count[p] = count.get(p, 0) + 1
    expect = sorted(p for p, c in count.items() if c >= 2)
    check(len(joints) == len(expect), "%d joints drawn, the model has %d (%s)"
          % (len(joints), len(expect), ",".join(expect)))
    for p in expect:
        check(any(near(j, to_svg(pt[p])) for j in joints), "joint %s not drawn at its place" % p)

    # ---- bodies: the outline segments, vertex by vertex ----
    wheel_of = {w["body"]: w for w in model["wheels"].values()}
    seg_want = []
    for name, b in model["bodies"].items():
        ps = b["points"]
        if name in wheel_of:
            hub = wheel_of[name]["hub"]
            other = ps[1] if ps[0] == hub else ps[0]
            h, o, r = pt[hub], pt[other], wheel_of[name]["radius"]
            L = math.hypot(o[0] - h[0], o[1] - h[1])
            seg_want.append((h, (h[0] + r * (o[0] - h[0]) / L, h[1] + r * (o[1] - h[1]) / L)))
        elif len(ps) == 3:
            seg_want += [(pt[ps[i]], pt[ps[(i + 1) % 3]]) for i in range(3)]
        else:
            seg_want += [(pt[ps[0]], pt[q]) for q in ps[1:]]
    seg_got = [(s[i], s[i + 1]) for s in bodies for i in range(len(s) - 1)]
    check(len(seg_got) == len(seg_want), "%d body segments drawn, %d defined"
          % (len(seg_got), len(seg_want)))
    for a, b in seg_want:
        A, B = to_svg(a), to_svg(b)
        check(any((near(A, g0) and near(B, g1)) or (near(A, g1) and near(B, g0))
                  for g0, g1 in seg_got),
              "body segment (%.4f, %.4f)-(%.4f, %.4f) m not drawn" % (a + b))

    # ---- wheels: closed circles of their radius about their hubs ----
    check(len(wheels) == len(model["wheels"]), "%d wheel circles" % len(wheels))
    for name, w in model["wheels"].items():
        c, r = to_svg(pt[w["hub"]]), w["radius"] * ax
        ok = any(len(s) > 36 and near(s[0], s[-1]) and
                 all(abs(math.hypot(q[0] - c[0], q[1] - c[1]) - r) <= TOL for q in s) and
                 max(q[1] for q in s) - min(q[1] for q in s) > 1.99 * r
                 for s in wheels)
        check(ok, "wheel %s: no closed circle of radius %g m about its hub" % (name, w["radius"]))

    # ---- the shock between its eyes ----
    sh = model["springs"][model["shock"]]["between"]
    A, B = to_svg(pt[sh[0]]), to_svg(pt[sh[1]])
    check(len(springs) == 1 and len(springs[0]) == 2 and
          ((near(springs[0][0], A) and near(springs[0][1], B)) or
           (near(springs[0][0], B) and near(springs[0][1], A))), "the shock not between its eyes")

    # ---- the chain: upper run tangent to both pitch circles ----
    ring, cog = model["chain"]["ring"], model["chain"]["cog"]

    def pitch_radius(teeth):
        return 0.0127 / (2 * math.sin(math.pi / teeth))

    check(len(chain) == 3 and len(chain[0]) == 2, "chain: %d polylines" % len(chain))
    if len(chain) == 3:
        for s, sprocket in ((chain[1], ring), (chain[2], cog)):
            c, r = to_svg(pt[sprocket["centre"]]), pitch_radius(sprocket["teeth"]) * ax
            check(all(abs(math.hypot(q[0] - c[0], q[1] - c[1]) - r) <= TOL for q in s),
                  "sprocket of %d teeth: not its pitch circle about %s"
                  % (sprocket["teeth"], sprocket["centre"]))
        t1, t2 = chain[0]
        run_dir = (t2[0] - t1[0], t2[1] - t1[1])
        run_len = math.hypot(*run_dir)
        for t, sprocket in ((t1, ring), (t2, cog)):
            c = to_svg(pt[sprocket["centre"]])
            rad = (t[0] - c[0], t[1] - c[1])
            r = pitch_radius(sprocket["teeth"]) * ax
            check(abs(math.hypot(*rad) - r) <= TOL, "chain run does not end on the %s's circle"
                  % sprocket["centre"])
            # at right angles to the radius: the run's component along it within rounding
            check(abs((rad[0] * run_dir[0] + rad[1] * run_dir[1]) / run_len) <= 2 * TOL * r / 10
                  + TOL, "chain run not tangent at %s" % sprocket["centre"])
            check(rad[1] < 0, "chain run below the %s (SVG y grows downwards)" % sprocket["centre"])

    # ---- the instant centre: the kinematics' (frame-local) carried by the frame's pose ----
    def pose(name):
        b = model["bodies"][name]
        ps = b["points"]
        loc = b.get("local") or [[0, 0], [b["length"], 0]]
        g0, g1 = pt[ps[0]], pt[ps[1]]
        th = (math.atan2(g1[1] - g0[1], g1[0] - g0[0]) -
              math.atan2(loc[1][1] - loc[0][1], loc[1][0] - loc[0][0]))
        c, s = math.cos(th), math.sin(th)

        def apply(q):
            dx, dy = q[0] - loc[0][0], q[1] - loc[0][1]
            return (g0[0] + c * dx - s * dy, g0[1] + s * dx + c * dy)
        for p, q in zip(ps, loc):  # a rigid body: every point where its pose puts it
            check(math.hypot(apply(q)[0] - pt[p][0], apply(q)[1] - pt[p][1]) < 1e-6,
                  "body %s: point %s off its pose" % (name, p))
        return apply

    frame_pose = pose("frame")
    ic = frame_pose((float(k["ic_x_m"]), float(k["ic_y_m"])))
    check(len(ic_marks) == 1 and near(ic_marks[0], to_svg(ic)),
          "instant centre drawn at %s, the kinematics' at %s" % (ic_marks, to_svg(ic)))
    check(near(to_svg(ic), to_svg(pt["P"])), "the single pivot's instant centre is not P")

    # ---- the anti-squat line ----
    info = run([bobsim, "info", MODEL])
    mass = total = 0.0
    com_y = 0.0
    for name in model["bodies"]:
        m = re.search(r"^%s\s+([-\d.]+)\s+[-\d.]+\s+([-\d.]+)\s+([-\d.]+)$" % re.escape(name),
                      info, re.M)
        if not check(m is not None, "info: no line for body %s" % name):
            return
        mb, c = float(m.group(1)), (float(m.group(2)), float(m.group(3)))
        com_y += mb * pose(name)(c)[1]
        total += mb
    com_y /= total
    rear, front = model["wheels"]["rear"]["hub"], model["wheels"]["front"]["hub"]
    h = float(k["anti_squat_pct"]) / 100 * com_y
    want_a, want_b = to_svg((pt[rear][0], 0.0)), to_svg((pt[front][0], h))
    ok = len(antisquat) == 1 and len(antisquat[0]) == 2
    check(ok and near(antisquat[0][0], want_a) and near(antisquat[0][1], want_b, 2 * TOL),
          "anti-squat line %s, want %s to %s (%.2f %% of the centre of mass's height %.4f m)"
          % (antisquat, want_a, want_b, float(k["anti_squat_pct"]), com_y))
    if ok:
        # through the chain line's intersection with the line from the rear axle to the IC
        (p1, p2), R, I = chain[0], to_svg(pt[rear]), ic_marks[0] if ic_marks else to_svg(ic)
        d1 = (p2[0] - p1[0], p2[1] - p1[1])
        d2 = (I[0] - R[0], I[1] - R[1])
        den = d1[0] * d2[1] - d1[1] * d2[0]
        t = ((R[0] - p1[0]) * d2[1] - (R[1] - p1[1]) * d2[0]) / den
        X = (p1[0] + t * d1[0], p1[1] + t * d1[1])
        a, b = antisquat[0]
        dist = abs((b[0] - a[0]) * (X[1] - a[1]) - (b[1] - a[1]) * (X[0] - a[0])) / math.hypot(
            b[0] - a[0], b[1] - a[1])
        # the intersection comes from rounded ends: its error grows with 1 / sin(angle)
        sin = abs(den) / math.hypot(*d1) / math.hypot(*d2)
        check(dist <= 4 * TOL / sin, "anti-squat line misses the force centre by %.3f" % dist)

    # ---- the road ----
    y0 = to_svg((0, 0))[1]
    check(len(road) == 1 and all(abs(q[1] - y0) <= TOL for q in road[0]), "the road is not y = 0")


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as scratch:
        main(sys.argv[1], scratch)
    print("%d passed, %d failed" % (passed, failed))
    sys.exit(1 if failed else 0)
