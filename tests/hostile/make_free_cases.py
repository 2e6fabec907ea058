#!/usr/bin/env python3
"""Writes the hostile model files tests/bad/h_free_*.yaml of the free-running variant's keys
from models/single_pivot_free.yaml and models/single_pivot.yaml, one defect each (run from
the repository root; the files are committed). Their expected exit status and field are in
tests/hostile/cases.tsv."""

base = open("models/single_pivot.yaml").read()
cases = {}  # name -> bytes


def edit(name, text, *pairs):
    """text with each (old, new) of pairs replaced; each old must occur exactly once."""
    for old, new in pairs:
        n = text.count(old)
        assert n == 1, (name, old, f"found {n} times")
        text = text.replace(old, new)
    return text


def sub(name, old, new, text=None):
    cases[name] = edit(name, base if text is None else text, (old, new)).encode()


# ---- the free-running variant's keys (models/single_pivot_free.yaml) -------------------
free = open("models/single_pivot_free.yaml").read()
free_torque = "angle: theta, theta_origin: horizontal}"
free_drag = "  drag: {body: frame, rho: 1.2, cda: 0.45}"
for name, old, new in [
        ("free_chain_model_word", "  model: constraint", "  model: belt"),
        ("free_freewheel_word", "  freewheel: true ", "  freewheel: maybe "),
        ("free_torque_angle_unknown", free_torque, "angle: omega, theta_origin: horizontal}"),
        ("free_torque_angle_distance", free_torque, "angle: s, theta_origin: horizontal}"),
        ("free_torque_angle_other_body", free_torque, "angle: phi_rear, theta_origin: horizontal}"),
        ("free_theta_origin_word", free_torque, "angle: theta, theta_origin: bottom}"),
        ("free_max_cadence_negative", free_torque,
         "angle: theta, theta_origin: horizontal, max_cadence_rpm: -10}"),
        ("free_drag_rho_negative", free_drag, "  drag: {body: frame, rho: -1.2, cda: 0.45}"),
        ("free_drag_cda_huge", free_drag, "  drag: {body: frame, rho: 1.2, cda: 45}"),
        ("free_drag_body_unknown", free_drag, "  drag: {body: rider, rho: 1.2, cda: 0.45}"),
        ("free_drag_rho_missing", free_drag, "  drag: {body: frame, cda: 0.45}"),
        ("free_drag_wind_text", free_drag, "  drag: {body: frame, rho: 1.2, cda: 0.45, wind: calm}"),
        ("free_crr_text", "  rolling: {crr: 0.012}", "  rolling: {crr: low}"),
        ("free_crr_huge", "  rolling: {crr: 0.012}", "  rolling: {crr: 5}"),
        ("free_resistance_unknown_key", "  rolling: {crr: 0.012}", "  lift: {cl: 0.1}"),
        ("free_gear_kept", "  # no gear relation: the chain constraint below ties the rear wheel to the crank\n",
         "  - name: gear 38 x 14\n    vector: [5, 4]\n    relative_to: rear_triangle\n"
         "    sense: cw\n    input: theta\n    ratio: chain\n")]:
    cases[name] = edit(name, free, (old, new)).encode()
# the force model's chain takes no freewheel; a torque without angle no theta_origin
sub("free_freewheel_force_chain", "  torque: rider\n", "  torque: rider\n  freewheel: true\n")
sub("free_theta_origin_without_angle", "mean: torque, ripple: 1, harmonic: 2}",
    "mean: torque, ripple: 1, harmonic: 2, theta_origin: top}")

for name, data in cases.items():
    with open(f"tests/bad/h_{name}.yaml", "wb") as f:
        f.write(data)
print(len(cases), "free-running cases")
