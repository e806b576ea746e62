"""The scenario schema: every field of ``scenarios/base.yaml`` with its SI unit and limits.

A declarative table rather than pydantic models: the loader walks it to reject unknown keys
with a suggestion, parse each leaf with the right unit and name the dotted path in every
message. Cross-field ("impossible geometry") checks are in
:func:`crashlab.scenario.consistency.consistency_problems`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

Kind = Literal["quantity", "bool", "enum", "number", "floats", "string"]


@dataclass(frozen=True)
class Field:
    """One leaf of the schema.

    ``unit`` is the SI unit of a quantity (pint-readable, e.g. "N*m/rad"), or of the items of
    a ``floats`` list; '' otherwise. ``lo``/``hi`` bound the SI value (``*_open``: strict);
    ``limits`` is how the bounds are written in messages when SI would be unfriendly (angles).
    """

    kind: Kind
    unit: str = ""
    choices: tuple[str, ...] = ()
    lo: float | None = None
    lo_open: bool = False
    hi: float | None = None
    hi_open: bool = False
    limits: str = ""
    # (low, high) SI: outside it the model still runs but the value is unlikely to be meant
    # (a warning); lo/hi are where the model stops meaning anything (an error)
    plausible: tuple[float, float] | None = None
    # a field with a default may be left out of every file (crashlab's limits on work)
    default: str | None = None

    def plausibility_problem(self, value: float) -> str | None:
        """Message if ``value`` (SI) is outside the plausible range, else None."""
        if self.plausible is None:
            return None
        lo, hi = self.plausible
        if lo <= value <= hi:
            return None
        u = f" {self.unit}" if self.unit else ""
        return f"is outside the plausible range {lo:g}{u} to {hi:g}{u}"

    def bound_problem(self, value: float) -> str | None:
        """Message if ``value`` (SI) is outside the bounds, else None."""
        u = f" {self.unit}" if self.unit else ""
        bad_lo = self.lo is not None and (value <= self.lo if self.lo_open else value < self.lo)
        bad_hi = self.hi is not None and (value >= self.hi if self.hi_open else value > self.hi)
        if not (bad_lo or bad_hi):
            return None
        if self.limits:
            return f"must be {self.limits}"
        if bad_lo and value <= 0 and self.lo is not None and self.lo > 0:
            return "must be positive (> 0)"
        if self.lo is not None and self.hi is not None:
            return f"must be between {self.lo:g}{u} and {self.hi:g}{u}"
        if bad_lo:
            if self.lo == 0:
                return "must be positive (> 0)" if self.lo_open else "must not be negative (>= 0)"
            return f"must be {'>' if self.lo_open else '>='} {self.lo:g}{u}"
        return f"must be {'<' if self.hi_open else '<='} {self.hi:g}{u}"


def q(unit: str, lo: float | None = None, lo_open: bool = False, **kw: Any) -> Field:
    """A quantity field in SI ``unit``."""
    return Field("quantity", unit=unit, lo=lo, lo_open=lo_open, **kw)


def pos(unit: str) -> Field:
    """A strictly positive quantity."""
    return q(unit, 0.0, True)


def nonneg(unit: str) -> Field:
    """A non-negative quantity."""
    return q(unit, 0.0, False)


def mass(lo: float, plausible: tuple[float, float]) -> Field:
    """A mass [kg]: refused below ``lo`` (the model's stiffnesses then mean nothing), warned
    about outside ``plausible``."""
    return Field("quantity", unit="kg", lo=lo, hi=1e6, plausible=plausible)


# 300 km/h: beyond any road crash the contact laws and occupant model were set up for;
# above 150 km/h a warning (the paper's cases are 20-40 km/h)
_SPEED_MAX = 300 / 3.6
_SPEED_PLAUSIBLE = (0.0, 150 / 3.6)
# crashlab's limits on work, checked before the solve (raise them on purpose)
DEFAULT_MAX_STEPS = 200_000
DEFAULT_MAX_SAMPLES = 200_000
MAX_ANIMATION_FRAMES = 20_000
"""Frames of a run's animation at most (duration / output.animation_frame_step): 10 s at
0.5 ms, 13 minutes of video at 25 frames/s; every frame is drawn and held while encoding."""


def enum(*choices: str) -> Field:
    """One of ``choices`` (text, case-sensitive)."""
    return Field("enum", choices=choices)


BOOL = Field("bool")
STRING = Field("string")

_DEG = math.pi / 180.0


def _contact(law: bool = False, laws: tuple[str, ...] | None = None) -> dict[str, Field]:
    """Table 7 stiffness and damping; with ``law``, also the choice of force law (Eq. 14 or
    a tabulated foam pad, crashlab/model/contact.py; ``laws`` when the pair has more) and
    the foam's curve."""
    fields = {"stiffness": pos("N/m"), "damping": nonneg("N*s/m")}
    if law:
        fields |= {
            "law": enum(*(laws or CONTACT_LAWS)),
            # foam: force-deflection curve F(d), then its last slope (bottoming)
            "foam_deflection": Field("floats", unit="m", lo=0.0),
            "foam_force": Field("floats", unit="N", lo=0.0),
            # foam: Hunt-Crossley damping, f = F(d) (1 + alpha d'), never below zero
            "foam_damping": nonneg("s/m"),
        }
    return fields


# Force laws a contact with a ``law`` field can have: an option, documented with what each
# choice builds in crashlab/model/options.py.
CONTACT_LAWS = ("eq14", "foam")
# The head-headrest and chin-chest pairs': also on the head's outline
# (crashlab/model/surface_contact.py), the force at the contact point, with Eq. 14 or the foam
# curve (issue 20)
HEAD_OUTLINE_LAWS = (*CONTACT_LAWS, "outline", "outline_foam")
POINT_OR_OUTLINE_LAWS = ("eq14", "outline")  # at a point, or on the body's outline


def _brake() -> dict[str, Field]:
    return {"enabled": BOOL, "start_time": nonneg("s"), "deceleration": nonneg("m/s^2")}


SCHEMA: dict[str, Any] = {
    "collision": {
        "type": enum("frontal", "rear", "sled", "t1_driven"),
        "striker_speed": q("m/s", 0.0, True, hi=_SPEED_MAX, plausible=_SPEED_PLAUSIBLE),
        "struck_speed": q("m/s", 0.0, hi=_SPEED_MAX, plausible=_SPEED_PLAUSIBLE),
        "contact_time": nonneg("s"),
        "duration": q("s", 0.0, True, plausible=(0.0, 10.0)),
    },
    "sled": {
        # collision.type: sled. Vehicle 1 follows this acceleration pulse; no striker.
        "pulse": enum("triangle", "trapezoid", "half_sine", "table"),
        "delta_v": pos("m/s"),
        "peak_acceleration": pos("m/s^2"),
        "rise_fraction": Field("number", lo=0.0, lo_open=True, hi=1.0),
        "fall_fraction": Field("number", lo=0.0, lo_open=True, hi=1.0),
        "start_time": nonneg("s"),
        # table: CSV of time and acceleration, relative to the scenario file being run
        "pulse_file": STRING,
        "pulse_time_unit": STRING,
        "pulse_acceleration_unit": STRING,
    },
    "t1": {
        # collision.type: t1_driven (crashlab/model/parts/t1_drive.py). The neck and head on a T1
        # body whose x, z and rotation follow the columns of a CSV; each column is a
        # displacement or an acceleration (integrated from rest at the record's start).
        "motion_file": STRING,
        "subject": STRING,  # replaces {subject} in the column names below
        "time_column": STRING,
        "time_unit": STRING,
        "x_column": STRING,
        "x_input": enum("acceleration", "displacement"),
        "x_unit": STRING,
        "x_sign": Field("number", lo=-1.0, hi=1.0),
        "z_column": STRING,
        "z_input": enum("acceleration", "displacement"),
        "z_unit": STRING,
        "z_sign": Field("number", lo=-1.0, hi=1.0),
        "rotation_column": STRING,
        "rotation_input": enum("acceleration", "displacement"),
        "rotation_unit": STRING,
        "rotation_sign": Field("number", lo=-1.0, hi=1.0),
        # T1 x relative to the sled (the output frame); empty: the sled is the drive's frame
        "sled_x_column": STRING,
        "sled_x_unit": STRING,
    },
    "environment": {
        "gravity": nonneg("m/s^2"),
        "road_bump_height": nonneg("m"),
        "road_bump_position": q("m"),
        "road_bump_length": pos("m"),
    },
    "vehicle_geometry": {
        "front_axle_to_cg": pos("m"),
        "wheelbase": pos("m"),
        "front_overhang": pos("m"),
        "rear_overhang": pos("m"),
        "cg_height": pos("m"),
        "bumper_height": pos("m"),
        "wheel_radius": pos("m"),
        "pitch_radius_of_gyration": pos("m"),
        "caster_angle": q("rad", -45 * _DEG, hi=45 * _DEG, limits="between -45 deg and 45 deg"),
    },
    "vehicle_1": {"mass": mass(10.0, (300.0, 40_000.0)), "brake": _brake()},
    "vehicle_2": {"mass": mass(10.0, (300.0, 40_000.0)), "brake": _brake()},
    "wheels": {
        "mass": mass(0.1, (2.0, 200.0)),
        "suspension_stiffness": pos("N/m"),
        "suspension_damping": nonneg("N*s/m"),
        "road_stiffness": pos("N/m"),
        "road_damping": nonneg("N*s/m"),
    },
    "vehicle_contact": {
        # eq14: the paper's Table 7 spring-damper; crush: a crush law with unloading
        # (crashlab/model/parts/vehicle_contact.py)
        "law": enum("eq14", "crush"),
        "stiffness": pos("N/m"),
        "damping": nonneg("N*s/m"),
        "smoothing": enum("none", "linear", "smoothstep"),
        "smoothing_width": nonneg("m"),
        "loading_damping": nonneg("s/m"),
        "unloading_damping": nonneg("s/m"),
    },
    "interior": {
        "dashboard_mass": pos("kg"),
        "airbag_mass": pos("kg"),
        "lower_seat_mass": pos("kg"),
        "upper_seat_mass": pos("kg"),
        "headrest_mass": pos("kg"),
        "airbag_enabled": BOOL,
        "airbag_height": pos("m"),
        "airbag_centre_z": q("m"),
        "seat_reference_x": q("m"),
        "seat_reference_z": q("m"),
        "cushion_height": q("m"),
        "backrest_pivot_x": q("m"),
        "backrest_pivot_z": q("m"),
        "backrest_angle": q("rad", -90 * _DEG, hi=90 * _DEG, limits="between -90 deg and 90 deg"),
        "backrest_length": pos("m"),
        "backrest_inertia": pos("kg*m^2"),
        "backrest_stiffness": pos("N*m/rad"),
        "backrest_damping": nonneg("N*m*s/rad"),
        "headrest_height": pos("m"),
        "backset": nonneg("m"),
        # the head-headrest contact acts on a pad of this height, centred on the headrest
        "headrest_pad_height": pos("m"),
        "dashboard_x": q("m"),
        "airbag_x": q("m"),
    },
    "occupant": {
        "lower_body_mass": mass(0.1, (5.0, 100.0)),
        "upper_body_mass": mass(0.1, (5.0, 150.0)),
        "vertebra_mass": mass(1e-3, (0.02, 2.0)),
        "head_mass": mass(0.1, (1.0, 15.0)),
        "lower_body_inertia": pos("kg*m^2"),
        "upper_body_inertia": pos("kg*m^2"),
        "vertebra_inertia": pos("kg*m^2"),
        "head_inertia": pos("kg*m^2"),
        "lumbar_height": nonneg("m"),
        "torso_length": pos("m"),
        "torso_depth": pos("m"),
        "neck_length": pos("m"),
        "neck_angle": q("rad", -60 * _DEG, hi=60 * _DEG, limits="between -60 deg and 60 deg"),
        "head_cg_forward": q("m"),
        "head_cg_up": q("m"),
        "head_radius": pos("m"),
        # the head's sagittal outline for the outline contacts (issue 20): an ellipse of
        # this length (front-back) and height, its centre this far ahead of and above the
        # head's centre of mass (head frame at design)
        "head_outline_length": pos("m"),
        "head_outline_height": pos("m"),
        "head_outline_forward": q("m"),
        "head_outline_up": q("m"),
        # the jaw: a circle of this radius about a point this far ahead of and above the
        # head's centre of mass (negative: below it)
        "head_jaw_radius": pos("m"),
        "head_jaw_forward": q("m"),
        "head_jaw_up": q("m"),
        # the torso's outline: its front-top corner cut from T1 to the sternal notch, this far
        # below T1 on the chest's front; the back's bearing circles' radius
        "sternal_notch_drop": nonneg("m"),
        "back_radius": pos("m"),
        "chin_clearance": nonneg("m"),
        "lumbar_stiffness": pos("N*m/rad"),
        "lumbar_damping": nonneg("N*m*s/rad"),
        "neck_stiffness": pos("N*m/rad"),
        "neck_damping": nonneg("N*m*s/rad"),
        "neck_spring_applies_to": enum("each_joint", "whole_neck"),
        # table5: neck_stiffness/neck_damping above; nbdl_calibrated: the neck calibrated on
        # the NBDL 15 g volunteers (crashlab/model/neck.py, with its source)
        # segment_tables: the Nightingale 2007 / Panjabi 2001 joint tables x the scales below,
        # plus neck_stiffness/neck_damping per joint and the axial spring; validated: those
        # calibrated on NBDL 15 g and Stemper 2004 (crashlab/model/neck.py, VALIDATED)
        "neck_model": enum("table5", "nbdl_calibrated", "segment_tables", "validated"),
        "neck_flexion_scale": Field("number", lo=0.0, hi=100.0),
        "neck_extension_scale": Field("number", lo=0.0, hi=100.0),
        # along the neck, at T1 (0 N/m: rigid, no axial joint)
        "neck_axial_stiffness": nonneg("N/m"),
        "neck_axial_damping": nonneg("N*s/m"),
        # the tables' hysteresis (segment_tables; crashlab/model/neck_tables.py Hysteresis):
        # unloading at this fraction of the loading curve (1: elastic), switching between the
        # two over joint speeds of about neck_hysteresis_rate
        "neck_unloading_ratio": Field("number", lo=0.0, hi=1.0, lo_open=True),
        "neck_hysteresis_rate": pos("rad/s"),
        # postural muscle tone (every neck_model):
        # a constant extension moment at each neck joint, this fraction of the design
        # posture's gravity moment there (1: the living neck holds its posture at rest;
        # 0: none, a post-mortem specimen)
        "neck_muscle_tone": Field("number", lo=0.0, hi=1.0),
        # stiffening end of each neck joint (table5 model): an extra restoring moment
        # neck_end_stiffness * (|angle| - neck_end_angle)^2 beyond neck_end_angle
        "neck_end_stiffness": nonneg("N*m/rad^2"),
        "neck_end_angle": q("rad", 0.0, hi=90 * _DEG, limits="between 0 deg and 90 deg"),
        # the occupant's size (crashlab/scenario/sizes.py): a Hybrid III family member, or
        # custom with the three fields below; expanded into the fields above when loaded
        "size": Field("enum", choices=("50M", "5F", "95M", "custom"), default="50M"),
        "sex": Field("enum", choices=("male", "female"), default="male"),
        "stature": Field("quantity", unit="m", lo=0.0, lo_open=True, default="1.75 m"),
        "body_mass": Field("quantity", unit="kg", lo=0.0, lo_open=True, default="78.2 kg"),
    },
    "seatbelt": {
        # x_only: the paper's belts along the car's x axis; anchored: straps to real anchors
        # (crashlab/model/parts/belt.py)
        "geometry": enum("x_only", "anchored"),
        "tension_only": BOOL,
        "lap_angle": q("rad", 0.0, True, hi=90 * _DEG, limits="between 0 deg and 90 deg"),
        "lap_length": pos("m"),
        "upper_anchor_x": q("m"),
        "upper_anchor_z": q("m"),
        # Non-negative, not positive: 0 N/m is a legitimate "unbelted" study.
        "torso_stiffness": nonneg("N/m"),
        "torso_damping": nonneg("N*s/m"),
        "lap_stiffness": nonneg("N/m"),
        "lap_damping": nonneg("N*s/m"),
    },
    "contacts": {
        "head_headrest": _contact(law=True, laws=HEAD_OUTLINE_LAWS)
        | {
            # laws eq14 and outline: the pad's bottoming, f = s(d) (k d + k_b (d - d_b)+ + b d')
            # (crashlab/model/contact.py Bottoming; the foam laws' curves carry their own)
            "bottoming_depth": nonneg("m"),
            "bottoming_stiffness": nonneg("N/m"),
        },
        "head_upper_seat": _contact() | {"law": enum(*POINT_OR_OUTLINE_LAWS)},
        "head_airbag": _contact(law=True, laws=HEAD_OUTLINE_LAWS),
        # not in Table 7: the chest on the airbag (none: the paper's model has no such pair)
        "upper_body_airbag": _contact() | {"law": enum("none", *POINT_OR_OUTLINE_LAWS)},
        "head_upper_body": _contact(law=True, laws=HEAD_OUTLINE_LAWS),
        "head_dashboard": _contact(),
        "upper_body_dashboard": _contact(),
        "lower_body_lower_seat": _contact(),
        "upper_body_backrest": _contact() | {"law": enum(*POINT_OR_OUTLINE_LAWS)},
        "lower_body_backrest": _contact() | {"law": enum(*POINT_OR_OUTLINE_LAWS)},
        "smoothing": enum("none", "linear", "smoothstep"),
        "smoothing_width": nonneg("m"),
    },
    "thigh_cushion": {
        # opt-in part crashlab adds (not in the paper): the thigh on the seat cushion
        "enabled": BOOL,
        "forward": pos("m"),
        "stiffness": pos("N/m"),
        "damping": nonneg("N*s/m"),
    },
    "headrest": {
        "mode": enum("passive", "active"),
        # an option: what each choice builds is documented in crashlab/model/options.py
        "actuator": enum("guided", "head_force", "locking"),
        "sensor_x": q("m"),
        "sensor_z": q("m"),
        "sensor_filter_cutoff": nonneg("Hz"),
        "sensor_noise": nonneg("m/s^2"),
        "sensor_noise_seed": Field("number", lo=0.0),
        "threshold": pos("m/s^2"),
        "trigger_min_duration": nonneg("s"),
        "force": nonneg("N"),
        "force_profile": enum("step", "ramp"),
        "ramp_time": nonneg("s"),
        "activation_delay": nonneg("s"),
        "latch": BOOL,
        "hold_time": nonneg("s"),
        "guide_stiffness": pos("N/m"),
        "guide_damping": nonneg("N*s/m"),
        "stroke": pos("m"),
        "stop_stiffness": pos("N/m"),
        # actuator locking only: the stroke's travel time
        "deploy_time": pos("s"),
    },
    "criteria": {
        "nkm_shear_intercept": pos("N"),
        "nkm_flexion_intercept": pos("N*m"),
        "nkm_extension_intercept": pos("N*m"),
        "head_restraint_contact_threshold": nonneg("N"),
        "nic_filter_class": Field("number", lo=0.0),
    },
    "solver": {
        "method": enum("generalized_alpha", "trapezoidal", "ode23", "rk33", "rk44", "dopri5"),
        "step": pos("s"),
        # collision.duration / step may not exceed this (a 1 ns step would run for days)
        "max_steps": Field("number", lo=1.0, default=str(DEFAULT_MAX_STEPS)),
        "spectral_radius": Field("number", lo=0.0, hi=1.0),
        "relative_tolerance": Field("number", lo=0.0, lo_open=True),
        "absolute_tolerance": Field("number", lo=0.0, lo_open=True),
    },
    "settle": {"method": enum("static", "dynamic", "none")},
    "output": {
        "sample_rate": pos("Hz"),
        "spreadsheet_sample_rate": pos("Hz"),
        # samples per output column (sample_rate * duration): a 1 GHz rate needs 20 GB
        "max_samples": Field("number", lo=1.0, default=str(DEFAULT_MAX_SAMPLES)),
        "plots": BOOL,
        "isomme": BOOL,
        # the animation (animation.mp4, or .gif without an encoder) and the report page
        "animation": BOOL,
        "animation_frame_step": pos("s"),
        "report": BOOL,
        # figures: raster resolution, and an extra vector copy of each (none | svg | pdf)
        "plot_dpi": Field("number", lo=72.0, hi=600.0),
        "vector_plots": enum("none", "svg", "pdf"),
        # Times [s]: bare numbers are seconds, or "<number> <unit>" strings per item.
        "kinematics_times": Field("floats", unit="s", lo=0.0),
    },
}

# Top-level keys that are not parameters.
META_KEYS: tuple[str, ...] = ("name", "description", "extends")


def _flatten(node: Mapping[str, Any], prefix: str = "") -> dict[str, Field]:
    out: dict[str, Field] = {}
    for key, spec in node.items():
        path = f"{prefix}{key}"
        if isinstance(spec, Field):
            out[path] = spec
        else:
            out.update(_flatten(spec, f"{path}."))
    return out


def _sections(node: Mapping[str, Any], prefix: str = "") -> list[str]:
    out: list[str] = []
    for key, spec in node.items():
        if not isinstance(spec, Field):
            out.append(f"{prefix}{key}")
            out.extend(_sections(spec, f"{prefix}{key}."))
    return out


FIELDS: dict[str, Field] = _flatten(SCHEMA)
"""Every leaf by dotted path, in base.yaml order."""

SECTIONS: tuple[str, ...] = tuple(_sections(SCHEMA))
"""Every section (non-leaf) by dotted path."""


def node_at(path: str) -> Any:
    """The schema node (section dict or Field) at a dotted path, or None."""
    node: Any = SCHEMA
    for part in path.split(".") if path else []:
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node
