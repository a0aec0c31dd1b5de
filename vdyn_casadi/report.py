"""``vdyn report``: the handling report of a vehicle.

First version (foundation): the vehicle summary with its axle loads and tyre stiffnesses, and
the list of analyses that are not yet available.
"""

from __future__ import annotations

from .loads import axle_loads
from .tyres import aligning_stiffness, cornering_stiffness

MISSING = (
    "single-track derivatives of stability and gains against speed (Sects. 25.3-25.13)",
    "stability map, modes and root locus (Sect. 25.14)",
    "step-steer time histories and path (Sect. 25.15)",
    "low-speed off-tracking and ideal-steering limits (Sects. 25.1-25.2)",
    "free controls and steer-and-release (Sect. 25.14.2)",
    "articulated-vehicle analyses (Sects. 25.17-25.18)",
)


def run(vehicle, args) -> int:
    print(vehicle.summary())
    loads = axle_loads(vehicle, 100 / 3.6)
    print("  at 100 km/h:")
    for i, (ax, fz) in enumerate(zip(vehicle.axles, loads.tractor)):
        print(f"    axles[{i}]: F_z = {fz:.1f} N, C = {cornering_stiffness(vehicle.tyre, fz, ax.wheels):.1f} N/rad, "
              f"(M_z),alpha = {aligning_stiffness(vehicle.tyre, fz, ax.wheels):.1f} N m/rad")
    print("analyses not yet available in this version:")
    for item in MISSING:
        print(f"  - {item}")
    return 0
