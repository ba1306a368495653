"""Parameter sets of the dynamic wheelclimb model (report Table 3.1 and the scale rig).

``load_parameters("full_scale" | "scale_rig" | path)`` reads a YAML file whose keys are exactly the
fields of :class:`ParameterSet` (SI units). The built-in sets live in ``params/<name>.yaml`` beside
this module; every value there carries a comment with its source, and
``docs/parameters.md`` explains the corrections of OCR'd Table 3.1 values and the similarity rules
of the scale rig. Validation runs on construction, so ``dataclasses.replace`` variants are checked
too; a bad value raises ``ValueError`` naming the field and the reason.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import yaml

PARAMS_DIR = Path(__file__).resolve().parent / "params"
BUILTIN_NAMES = ("full_scale", "scale_rig", "scale_rig_fit_342")  # the last: identification.md


@dataclass(frozen=True)
class ParameterSet:
    """One vehicle (or rig) for the WHSET model, SI units; report symbols in the comments."""

    name: str
    profile_pair: str  # built-in pair name of profiles.builtin_pair
    wheelset_mass_kg: float  # m_w
    truck_mass_kg: float  # m_t
    wheelset_roll_inertia_kgm2: float  # I_xx
    wheelset_spin_inertia_kgm2: float  # I_yy
    wheelset_yaw_inertia_kgm2: float  # I_zz
    friction_coefficient: float  # mu
    youngs_modulus_pa: float  # E
    poisson_ratio: float  # epsilon (nu)
    axle_load_n: float  # F_z0: total vertical load at the two contacts, wheelset weight included
    forward_speed_mps: float  # V (default of a run)
    max_forward_speed_mps: float  # highest V accepted
    primary_lateral_stiffness_npm: float  # K_y
    primary_lateral_damping_nspm: float  # B_y
    primary_vertical_stiffness_npm: float  # K_z
    primary_vertical_damping_nspm: float  # B_z
    primary_roll_stiffness_nmprad: float  # K_phi
    primary_roll_damping_nmsprad: float  # B_phi
    primary_yaw_stiffness_nmprad: float  # K_psi: the yaw spring acting when yaw is free
    primary_yaw_damping_nmsprad: float  # B_psi
    axle_drag_damping_nmsprad: float  # WHSET BOMEGA: drag/braking moment -BOMEGA * Omega
    truck_yaw_rad: float  # psi_t (REP-103 yaw of the truck frame)
    steering_moment_nm: float  # M_z0
    roll_moment_nm: float  # M_xx0
    actuator_time_constant_s: float  # first-order lag of the applied lateral force (0: none)
    actuator_max_force_n: float  # largest |applied lateral force| accepted
    initial_lateral_offset_m: float  # wheelset y at t = 0 (REP-103, + left)
    stop_lateral_displacement_m: float  # |y| where WHSET stops the run (complete derailment)
    sample_rate_hz: float  # measurement chain digitisation rate
    filter_cutoff_hz: float  # anti-alias low-pass cut-off (-3 dB)
    filter_order: int  # Bessel filter poles
    accelerometer_noise_std_mps2: float  # white noise of the lateral accelerometer (when enabled)
    accelerometer_bias_mps2: float  # constant offset of the accelerometer
    force_noise_std_n: float  # white noise of each wheel-force channel (when enabled)
    force_bias_n: float  # constant offset of each wheel-force channel
    # Elastic contact and compliant track (docs/parameters.md, "Track and contact").
    rail_lateral_stiffness_npm: float  # each rail's lateral spring to its foundation
    rail_lateral_damping_nspm: float  # each rail's lateral damper
    rail_lateral_modal_mass_kg: float  # each rail's lateral modal mass
    rail_vertical_stiffness_npm: float  # each rail's vertical spring (half the pair's)
    rail_vertical_damping_nspm: float  # each rail's vertical damper
    rail_vertical_modal_mass_kg: float  # each rail's vertical modal mass
    contact_restitution: float  # Hunt-Crossley coefficient of restitution e, in (0, 1]
    contact_restitution_speed_mps: float  # approach speed at which e holds
    hold_stop_stiffness_npm: float  # the rig's one-sided lateral stop at the start offset, 0: none
    hold_stop_damping_nspm: float  # its damper
    # Height above the axle centre where the lateral suspension/linkage and applied forces reach
    # the wheelset (elastic model only; the rigid model takes the journals, eq 3.25): 0 at the
    # journals, minus the rolling radius at the rig's gimbal roll axis (App. B).
    lateral_load_height_m: float
    # Series lateral compliance between each wheel's tread and the wheelset's mass (elastic model
    # only): a tread mass on a lateral spring and damper (docs/parameters.md, "Series lateral
    # compliance"); stiffness 0 means none (the tread moves with the wheelset).
    wheel_lateral_stiffness_npm: float
    wheel_lateral_damping_nspm: float
    wheel_tread_mass_kg: float

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def shear_modulus_pa(self) -> float:
        """G = E / (2 (1 + nu)) of the wheel/rail material."""
        return self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def nominal_wheel_load_n(self) -> float:
        """Half the axle load: the vertical load of one wheel when centred."""
        return 0.5 * self.axle_load_n


_FIELDS = {field.name: field for field in dataclasses.fields(ParameterSet)}
_STRING_FIELDS = ("name", "profile_pair")

# (field, lower, upper, lower inclusive): every float field must be finite and in its range.
_POSITIVE = (
    "wheelset_mass_kg",
    "truck_mass_kg",
    "wheelset_roll_inertia_kgm2",
    "wheelset_spin_inertia_kgm2",
    "wheelset_yaw_inertia_kgm2",
    "youngs_modulus_pa",
    "axle_load_n",
    "forward_speed_mps",
    "max_forward_speed_mps",
    "actuator_max_force_n",
    "stop_lateral_displacement_m",
    "sample_rate_hz",
    "filter_cutoff_hz",
    "rail_lateral_stiffness_npm",
    "rail_lateral_modal_mass_kg",
    "rail_vertical_stiffness_npm",
    "rail_vertical_modal_mass_kg",
    "contact_restitution",
    "contact_restitution_speed_mps",
    "wheel_tread_mass_kg",
)
_NON_NEGATIVE = (
    "primary_lateral_stiffness_npm",
    "primary_lateral_damping_nspm",
    "primary_vertical_stiffness_npm",
    "primary_vertical_damping_nspm",
    "primary_roll_stiffness_nmprad",
    "primary_roll_damping_nmsprad",
    "primary_yaw_stiffness_nmprad",
    "primary_yaw_damping_nmsprad",
    "axle_drag_damping_nmsprad",
    "actuator_time_constant_s",
    "accelerometer_noise_std_mps2",
    "force_noise_std_n",
    "rail_lateral_damping_nspm",
    "rail_vertical_damping_nspm",
    "hold_stop_stiffness_npm",
    "hold_stop_damping_nspm",
    "wheel_lateral_stiffness_npm",
    "wheel_lateral_damping_nspm",
)
_SIGNED = (
    "truck_yaw_rad",
    "steering_moment_nm",
    "roll_moment_nm",
    "initial_lateral_offset_m",
    "accelerometer_bias_mps2",
    "force_bias_n",
    "lateral_load_height_m",
)
# Small-angle model (report 3.1.4): yaw and roll angles small; the rig's gimbal allows +-3 deg.
_MAX_TRUCK_YAW_RAD = math.radians(10.0)
# Lateral stop beyond 0.1 m is not a wheelset on a track.
_MAX_STOP_M = 0.1
_MAX_LOAD_HEIGHT_M = 1.0  # a wheel radius is ~0.5 m at full scale
_MAX_FILTER_ORDER = 8


def _fail(params: ParameterSet, field: str, why: str) -> None:
    value = getattr(params, field)
    raise ValueError(f"parameter set {params.name!r}: {field} = {value!r}: {why}")


def _validate(params: ParameterSet) -> None:
    for field in _STRING_FIELDS:
        value = getattr(params, field)
        if not isinstance(value, str) or not value.strip():
            _fail(params, field, "must be a non-empty string")
    if isinstance(params.filter_order, bool) or not isinstance(params.filter_order, int):
        _fail(params, "filter_order", "must be an integer")
    for field in _POSITIVE + _NON_NEGATIVE + _SIGNED:
        value = getattr(params, field)
        if isinstance(value, bool) or not isinstance(value, int | float):
            _fail(params, field, "must be a number")
        if not math.isfinite(value):
            _fail(params, field, "must be finite")
    for field in _POSITIVE:
        if getattr(params, field) <= 0.0:
            _fail(params, field, "must be > 0")
    for field in _NON_NEGATIVE:
        if getattr(params, field) < 0.0:
            _fail(params, field, "must be >= 0")
    if not 0.0 < params.friction_coefficient < 1.0:
        _fail(params, "friction_coefficient", "must be in (0, 1)")
    if params.contact_restitution > 1.0:
        _fail(params, "contact_restitution", "must be in (0, 1] (1: no dissipation)")
    if not 0.0 < params.poisson_ratio < 0.5:
        _fail(params, "poisson_ratio", "must be in (0, 0.5) for an elastic solid")
    if params.forward_speed_mps > params.max_forward_speed_mps:
        _fail(
            params,
            "forward_speed_mps",
            f"exceeds max_forward_speed_mps = {params.max_forward_speed_mps}",
        )
    if abs(params.truck_yaw_rad) > _MAX_TRUCK_YAW_RAD:
        _fail(params, "truck_yaw_rad", "outside the small-angle model (|psi_t| <= 10 deg)")
    if params.stop_lateral_displacement_m > _MAX_STOP_M:
        _fail(params, "stop_lateral_displacement_m", f"must be <= {_MAX_STOP_M} m")
    if abs(params.initial_lateral_offset_m) >= params.stop_lateral_displacement_m:
        _fail(
            params,
            "initial_lateral_offset_m",
            "must lie inside +-stop_lateral_displacement_m (the run would start derailed)",
        )
    if abs(params.lateral_load_height_m) > _MAX_LOAD_HEIGHT_M:
        _fail(params, "lateral_load_height_m", "must be within +-1 m of the axle centre")
    if not 1 <= params.filter_order <= _MAX_FILTER_ORDER:
        _fail(params, "filter_order", f"must be in 1..{_MAX_FILTER_ORDER}")
    if params.filter_cutoff_hz >= 0.5 * params.sample_rate_hz:
        _fail(params, "filter_cutoff_hz", "must be below the Nyquist frequency sample_rate_hz/2")


def _coerce(field: str, value: object, source: str) -> object:
    """YAML 1.1 reads ``2e6`` (no dot) as a string: accept numeric strings for float fields."""
    if field in _STRING_FIELDS or field == "filter_order" or not isinstance(value, str):
        return value
    try:
        return float(value)
    except ValueError:
        raise ValueError(f"{source}: {field} = {value!r} is not a number") from None


def _builtin_path(name: str) -> Path:
    return PARAMS_DIR / f"{name}.yaml"


def load_parameters(name_or_path: str | Path) -> ParameterSet:
    """The built-in parameter set of that name (BUILTIN_NAMES), or read from a YAML file path.

    The YAML mapping must hold every field of :class:`ParameterSet` and nothing else.
    """
    text = str(name_or_path)
    if text in BUILTIN_NAMES:
        path = _builtin_path(text)
    else:
        path = Path(text)
        if not path.is_file():
            raise ValueError(
                f"parameter set {text!r}: neither a built-in name {BUILTIN_NAMES} nor a file"
            )
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as error:
        raise ValueError(f"{path}: not valid YAML: {error}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping of parameter names to values")
    unknown = sorted(set(data) - set(_FIELDS))
    missing = sorted(set(_FIELDS) - set(data))
    if unknown:
        raise ValueError(f"{path}: unknown parameters {unknown}")
    if missing:
        raise ValueError(f"{path}: missing parameters {missing}")
    values = {key: _coerce(key, value, str(path)) for key, value in data.items()}
    return ParameterSet(**values)
