#!/usr/bin/env python3
"""Writes the hostile model files of the engines' surface, tests/bad/h_e_*.yaml, from the
IFToMM A01 pendulum (models/benchmarks/), the slider-crank and the pendulum, one defect
each: initial velocities, sliders, point masses, benchmark sections, control characters
in names, the run's keys (run from the repository root; the files are committed, so this
is only needed to change them). Their expected status and field are in
tests/hostile/cases.tsv."""

cases = {}  # name -> bytes


def edit(name, text, *pairs):
    """text with each (old, new) of pairs replaced; each old must occur exactly once."""
    for old, new in pairs:
        n = text.count(old)
        assert n == 1, (name, old, f"found {n} times")
        text = text.replace(old, new)
    return text

# ---- the engines' surface: initial velocities, sliders, point masses, benchmark
# sections, names with control characters, the run's keys (from the IFToMM A01 pendulum,
# the slider-crank and the pendulum) ------------------------------------------------------
a01 = open("models/benchmarks/A01_simple_pendulum.yaml").read()
slc = open("models/slider_crank.yaml").read()
for tag, v in [("huge", "1e200"), ("negative_huge", "-1e200"), ("over", "1.5e4"),
               ("overflow", "1e999"), ("nan", "nan"), ("inf", ".inf"), ("hex", "0x10"),
               ("text", "fast"), ("list", "[1, 2]"), ("empty", "")]:
    cases[f"e_vel_{tag}"] = (a01 + f"initial_velocity:\n  phi: {v}\n").encode()
cases["e_vel_unknown"] = (a01 + "initial_velocity:\n  psi: 1\n").encode()
cases["e_vel_component_z"] = (a01 + "initial_velocity:\n  P1.z: 1\n").encode()
cases["e_vel_repeated_keys"] = (a01 + "initial_velocity:\n" + "".join(
    f"  {k}: 0.1\n" for k in ["phi", "P1.x", "P1.y", "O.x", "O.y", "P1.x ", "phi ", "O.x ",
                               "O.y "])).encode()
cases["e_vel_not_mapping"] = (a01 + "initial_velocity: [phi, 1]\n").encode()
cases["e_vel_point_over"] = (a01 + "initial_velocity:\n  P1.y: -2e4\n").encode()
slider = "  guide: {body: piston, point: B, guide: ground, line: [O, G]}"
for tag, new in [("unknown_body", "body: pistn, point: B, guide: ground, line: [O, G]"),
                 ("unknown_point", "body: piston, point: Z, guide: ground, line: [O, G]"),
                 ("unknown_guide", "body: piston, point: B, guide: rail, line: [O, G]"),
                 ("line_same_point", "body: piston, point: B, guide: ground, line: [O, O]"),
                 ("line_one_point", "body: piston, point: B, guide: ground, line: [O]"),
                 ("line_unknown", "body: piston, point: B, guide: ground, line: [O, Q]"),
                 ("line_text", "body: piston, point: B, guide: ground, line: sideways"),
                 ("no_line", "body: piston, point: B, guide: ground"),
                 ("unknown_key", "body: piston, point: B, guide: ground, line: [O, G], grease: 1"),
                 ("guide_itself", "body: piston, point: B, guide: piston, line: [B, C]"),
                 ("point_not_on_body", "body: piston, point: A, guide: ground, line: [O, G]")]:
    cases[f"e_slider_{tag}"] = edit(tag, slc, (slider, "  guide: {" + new + "}")).encode()
cases["e_slider_not_mapping"] = edit("sl", slc, (slider, "  guide: [piston, B]")).encode()
cases["e_sliders_list"] = edit("sl", slc, ("sliders:\n" + slider, "sliders: [guide]")).encode()
pm = "  P1: {at: [1, 0], mass: 1.0}   # kg: the lumped mass"
for tag, v in [("huge", "1e308"), ("negative", "-1"), ("nan", "nan"), ("tiny", "1e-320"),
               ("text", "heavy"), ("over", "2e5")]:
    cases[f"e_point_mass_{tag}"] = edit(tag, a01, (pm, f"  P1: {{at: [1, 0], mass: {v}}}")).encode()
cases["e_point_at_huge"] = edit("pah", a01, (pm, "  P1: {at: [1e300, 0], mass: 1.0}")).encode()
dur, dtl, dig = "  duration: 10       # s: the reference time", "  dt: 1e-3           # s: the step of the digits target", "  digits: 3.9        # correct significant digits required at dt"
for tag, old, new in [("duration_zero", dur, "  duration: 0"), ("duration_negative", dur, "  duration: -10"),
                      ("duration_huge", dur, "  duration: 1e308"), ("duration_nan", dur, "  duration: nan"),
                      ("duration_over", dur, "  duration: 2e4"), ("dt_zero", dtl, "  dt: 0"),
                      ("dt_tiny", dtl, "  dt: 1e-300"), ("dt_over", dtl, "  dt: 1"),
                      ("dt_text", dtl, "  dt: small"), ("steps_over", dtl, "  dt: 1e-6"),
                      ("digits_over", dig, "  digits: 100"), ("digits_negative", dig, "  digits: -1"),
                      ("source_list", '  source: "IFToMM', '  source: ["IFToMM'),
                      ("unknown_key", dur, dur + "\n  tolerance: 1")]:
    text = edit(tag, a01, (old, new))
    if tag == "source_list":
        text = text.replace('tools/benchmark_models.py"\n', 'tools/benchmark_models.py"]\n', 1)
    cases[f"e_bench_{tag}"] = text.encode()
ref = "  reference:\n    P1.x: 0.2750874625761169    # m\n    P1.y: -0.9614192050991251   # m"
for tag, new in [("empty", "  reference: {}"), ("unknown", "  reference:\n    Q.x: 1"),
                 ("text", "  reference:\n    P1.x: left"), ("list", "  reference: [P1.x, 0.27]"),
                 ("nan", "  reference:\n    P1.x: nan"), ("missing", "")]:
    cases[f"e_bench_ref_{tag}"] = edit(tag, a01, (ref, new)).encode()
cases["e_bench_rates_unknown"] = (a01.rstrip("\n") + "\n  reference_rates:\n    Q.x: 1\n").encode()
for tag, old, new in [("name_esc", "name: A01 simple pendulum", 'name: "A01 \\e[2J"'),
                      ("name_newline", "name: A01 simple pendulum", 'name: "A01\\nsecond line"'),
                      ("name_tab", "name: A01 simple pendulum", 'name: "A01\\tpendulum"'),
                      ("name_del", "name: A01 simple pendulum", 'name: "A01\\x7f"'),
                      ("point_bell", pm, '  "P\\a1": {at: [1, 0], mass: 1.0}'),
                      ("body_esc", "  link: {points: [O, P1], mass: 0}", '  "li\\enk": {points: [O, P1], mass: 0}'),
                      ("coord_cr", "  phi: {angle: [O, P1]}", '  "ph\\ri": {angle: [O, P1]}'),
                      ("source_esc", '  source: "IFToMM', '  source: "\\e[31mIFToMM')]:
    cases[f"e_ctl_{tag}"] = edit(tag, a01, (old, new)).encode()
for tag, old, new in [("integrator_unknown", "start: assembled", "start: assembled\nintegrator: euler"),
                      ("integrator_list", "start: assembled", "start: assembled\nintegrator: [ali3p]"),
                      ("start_unknown", "start: assembled", "start: sideways"),
                      ("independent_unknown", "independent: [phi]", "independent: [psi]"),
                      ("independent_twice", "independent: [phi]", "independent: [phi, phi]"),
                      ("independent_empty", "independent: [phi]", "independent: []")]:
    cases[f"e_run_{tag}"] = edit(tag, a01, (old, new)).encode()

# ---- the natural solver's integrators named in the file (integrator: rmatrix, ali3p,
# ali3p4) on what each cannot take, and what it now can -----------------------------------
a02 = open("models/benchmarks/A02_nfourbar_N2.yaml").read()
a02_plain = "".join(l for l in a02.splitlines(True) if not l.startswith("integrator:"))
bike = open("models/single_pivot.yaml").read()
cases["e_int_rmatrix_turning_point"] = (a02_plain + "integrator: rmatrix\nindependent: [B0.x]\n").encode()
cases["e_int_rmatrix_cartesian"] = (edit("cart", a01, ("coordinates:\n  phi: {angle: [O, P1]}   # the link's angle from +x, ccw (rad)\n", ""),
                                         ("independent: [phi]\n", "integrator: rmatrix\n"))).encode()
held = edit("held", bike, ("angle_relations:\n", "angle_relations:\n  - {name: crank held, vector: [10, 11], relative_to: frame, angle_deg: 0}\n"))
cases["e_int_rmatrix_held_crank"] = (held + "integrator: rmatrix\n").encode()
cases["e_int_ali3p_held_crank"] = (held + "integrator: ali3p\n").encode()
tail = edit("tail", a01, ("  P1: {at: [1, 0], mass: 1.0}", "  P1: {at: [1, 0], mass: 1.0}\n  Q: [1.5, 0]"),
            ("  link: {points: [O, P1], mass: 0}", "  link: {points: [O, P1], mass: 0}\n  tail: {points: [P1, Q], mass: 0}"),
            ("independent: [phi]\n", ""))
cases["e_int_ali3p_massless_tail"] = (tail + "integrator: ali3p\n").encode()
cases["e_int_ali3p4_massless_tail"] = (tail + "integrator: ali3p4\n").encode()
chain = ["name: hanging chain", "gravity: {g: 9.81, grade_percent: 0}", "points:",
         "  P0: {at: [0, 0], fixed: true}"]
chain += [f"  P{i}: [{0.0707 * i:.4f}, {-0.0707 * i:.4f}]" for i in range(1, 11)]
chain += ["bodies:"] + [f"  link{i}: {{points: [P{i-1}, P{i}], mass: 0.1, inertia: 1e-4}}" for i in range(1, 11)]
chain = "\n".join(chain + ["start: assembled"]) + "\n"
cases["e_int_rmatrix_chain10"] = (chain + "integrator: rmatrix\n").encode()
cases["e_int_ali3p4_bike"] = (bike + "integrator: ali3p4\n").encode()
cases["e_int_ali3p_guide1000"] = (edit("guide", slc, ("  G: {at: [1, 0], fixed: true}", "  G: {at: [1000, 0], fixed: true}")) + "integrator: ali3p\n").encode()
cases["e_int_rmatrix_same_centre"] = (edit("centre", bike, ("  cog: {body: rear_wheel, centre: 5,", "  cog: {body: right_crank, centre: 10,")) + "integrator: rmatrix\n").encode()


for name, data in cases.items():
    with open(f"tests/bad/h_{name}.yaml", "wb") as f:
        f.write(data)
print(len(cases), "files")
