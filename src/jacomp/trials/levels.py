"""Error levels: the distributions of a campaign's plant errors, and one seeded draw of them.

A level names what differs between the simulated robot and the controller's model, each
quantity a `jacomp.trials.distributions` distribution. `draw_plant` turns a level into the
`jacomp.sim.ModelErrors` and `jacomp.sim.sensors.SensorModel` of one trial, seeded from
(campaign seed, level, trial index) and nothing else, so that trial i of a level is the same
plant for every controller (paired trials). Each quantity has its own random stream: adding
a quantity to a level does not change the draws of the others.
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, NamedTuple, TypedDict, TypeVar, cast, get_args

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidParameter
from ..sim import ModelErrors, Payload, Push, Slope
from ..sim.disturbances import SlopeDirection
from ..sim.sensors import SensorModel
from ._toml import Table
from .distributions import Distribution, Fixed, parse_quantity

__all__ = [
    "DISTURBANCES",
    "ERROR_KEYS",
    "PUSH_DIRECTIONS",
    "SENSOR_KEYS",
    "Disturbance",
    "ErrorLevel",
    "Nominal",
    "PayloadSpec",
    "PlantDraw",
    "PushSpec",
    "SlopeSpec",
    "draw_plant",
    "parse_errors",
]

Disturbance = Literal["payload", "slope", "push"]
"""A disturbance whose size the robustness margins bisect."""
DISTURBANCES: tuple[Disturbance, ...] = get_args(Disturbance)
"""Every `Disturbance`."""
SIZE_KEY: dict[str, str] = {"payload": "fraction", "slope": "angle_deg", "push": "delta_v"}
"""The key that sets each disturbance's size (the robustness margins bisect it)."""

PUSH_DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "forward": (1.0, 0.0, 0.0),
    "backward": (-1.0, 0.0, 0.0),
    "left": (0.0, 1.0, 0.0),
    "right": (0.0, -1.0, 0.0),
}
"""Push directions in the world frame of the walk's start (x forward, y to the left)."""

SENSOR_KEYS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(SensorModel))
"""The keys of a level's ``sensors`` table: the fields of `jacomp.sim.sensors.SensorModel`."""
ERROR_KEYS: tuple[str, ...] = (
    "mass_scale",
    "com_offset",
    "payload",
    "slope",
    "friction",
    "encoder_offset_deg",
    "servo_gain_scale",
    "effort_scale",
    "push",
    "sensors",
)
"""The keys of an error level (docs/trials.md)."""


@dataclass(frozen=True)
class PayloadSpec:
    """A point mass of ``fraction`` of the robot's nominal total mass on ``body``."""

    fraction: Distribution | None
    body: str = "torso"
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """In the body frame, m."""


@dataclass(frozen=True)
class SlopeSpec:
    """A floor tilted by ``angle_deg`` degrees, rising in ``direction`` (`jacomp.sim.Slope`)."""

    angle_deg: Distribution | None
    direction: Distribution


@dataclass(frozen=True)
class PushSpec:
    """A push that changes the whole robot's CoM velocity by ``delta_v`` m/s in ``direction``.

    Applied at mid single support of ``step`` (1 = the first single support of the walk), or
    at ``time`` s; a force on ``body`` over ``duration`` s.
    """

    delta_v: Distribution | None
    direction: Distribution
    step: Distribution | None = None
    time: Distribution | None = None
    body: str = "base"
    duration: float = 0.05


@dataclass(frozen=True)
class ErrorLevel:
    """The plant errors of one level; None (or empty) means none of that kind."""

    name: str
    mass_scale: Distribution | None = None
    """Mass and inertia factor of each MuJoCo body, drawn independently per body."""
    com_offset: Distribution | None = None
    """CoM displacement of each body, m, drawn independently per body and axis."""
    payload: PayloadSpec | None = None
    slope: SlopeSpec | None = None
    friction: Distribution | None = None
    """Floor sliding friction coefficient."""
    encoder_offset_deg: Distribution | None = None
    """Encoder offset of each joint, degrees, drawn independently per joint."""
    servo_gain_scale: Distribution | None = None
    """Factor on each joint servo's K_P and K_D, drawn independently per joint."""
    effort_scale: Distribution | None = None
    """Factor on the URDF effort limits (all joints)."""
    push: PushSpec | None = None
    sensors: Mapping[str, Distribution] = field(default_factory=dict)
    """`SensorModel` fields (noise standard deviations, delay in s)."""

    def merged_over(self, common: ErrorLevel) -> ErrorLevel:
        """This level on top of ``common``: its own entries win, sensor fields merge one by one."""
        own = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "sensors"}
        inherited = {k: getattr(common, k) for k, v in own.items() if v is None and k != "name"}
        return dataclasses.replace(self, **inherited, sensors={**common.sensors, **self.sensors})

    def with_size(self, disturbance: Disturbance, size: float) -> ErrorLevel:
        """The level with the size of ``disturbance`` fixed to ``size`` (the margins' bisection)."""
        spec = getattr(self, disturbance)
        return dataclasses.replace(
            self, **{disturbance: dataclasses.replace(spec, **{SIZE_KEY[disturbance]: Fixed(size)})}
        )


_Spec = TypeVar("_Spec", PayloadSpec, SlopeSpec, PushSpec)


def parse_errors(table: Table, *, name: str, open_size: Disturbance | None = None) -> ErrorLevel:
    """An `ErrorLevel` from the `ERROR_KEYS` of a TOML table (the caller checks its other keys).

    ``open_size``: that disturbance's size is left to the margins' bisection (None here) and
    must not be given.
    """

    def quantity(key: str, *, above: float | None = None) -> Distribution | None:
        return parse_quantity(table, key, above=above) if key in table else None

    def spec(key: Disturbance, parse: Callable[[Table, bool], _Spec]) -> _Spec | None:
        sub = table.table(key)
        if sub is None and open_size == key:
            sub = Table({}, path=table.path, key=table.where(key))
        return None if sub is None else parse(sub, open_size == key)

    # keyword arguments run in order: the quantities, the disturbances, the sensors
    return ErrorLevel(
        name=name,
        mass_scale=quantity("mass_scale", above=0.0),
        com_offset=quantity("com_offset"),
        friction=quantity("friction", above=0.0),
        encoder_offset_deg=quantity("encoder_offset_deg"),
        servo_gain_scale=quantity("servo_gain_scale", above=0.0),
        effort_scale=quantity("effort_scale", above=0.0),
        payload=spec("payload", _payload),
        slope=spec("slope", _slope),
        push=spec("push", _push),
        sensors=_sensors(table),
    )


def _sensors(table: Table) -> dict[str, Distribution]:
    sensors = table.table("sensors")
    if sensors is None:
        return {}
    sensors.check_keys(SENSOR_KEYS)
    return {key: parse_quantity(sensors, key, minimum=0.0) for key in sensors.data}


def _size(
    table: Table, key: str, open_size: bool, *, minimum: float | None = None, above: float | None = None
) -> Distribution | None:
    if open_size:
        if key in table:
            raise table.error(key, "the margins' bisection sets it: remove it here")
        return None
    return parse_quantity(table, key, minimum=minimum, above=above)


def _payload(table: Table, open_size: bool) -> PayloadSpec:
    table.check_keys(("fraction", "body", "offset"))
    fraction = _size(table, "fraction", open_size, above=0.0)
    body = table.text("body", default="torso")
    x, y, z = table.numbers("offset", 3, default=(0.0, 0.0, 0.0))
    return PayloadSpec(fraction=fraction, body=body, offset=(x, y, z))


def _slope(table: Table, open_size: bool) -> SlopeSpec:
    table.check_keys(("angle_deg", "direction"))
    angle = _size(table, "angle_deg", open_size, minimum=0.0)
    if angle is not None and not angle.bounds[1] < 30.0:
        raise table.error("angle_deg", f"must stay below 30°, got values up to {angle.bounds[1]:g}")
    return SlopeSpec(
        angle_deg=angle,
        direction=parse_quantity(table, "direction", kind="text", choices=get_args(SlopeDirection)),
    )


def _push(table: Table, open_size: bool) -> PushSpec:
    table.check_keys(("delta_v", "direction", "step", "time", "body", "duration"))
    if ("step" in table) == ("time" in table):
        raise table.error(None, "give either step (mid single support of that step) or time (s)")
    return PushSpec(
        delta_v=_size(table, "delta_v", open_size, minimum=0.0),
        direction=parse_quantity(table, "direction", kind="text", choices=tuple(PUSH_DIRECTIONS)),
        step=parse_quantity(table, "step", kind="integer", minimum=1) if "step" in table else None,
        time=parse_quantity(table, "time", minimum=0.0) if "time" in table else None,
        body=table.text("body", default="base"),
        duration=table.number("duration", default=0.05, above=0.0),
    )


class Nominal(NamedTuple):
    """What a draw needs to know of the nominal robot and its walk."""

    bodies: Mapping[str, float]
    """The plant's MuJoCo bodies and their nominal masses, kg."""
    joints: tuple[str, ...]
    mass: float
    """Nominal total mass, kg."""
    single_supports: NDArray[np.intp]
    """Sample index of the middle of each single support (`jacomp.walking.WalkPlan`)."""
    T: float
    """Sample period of the walk, s."""


class _ModelErrorArguments(TypedDict, total=False):
    """The `ModelErrors` fields a draw sets (the others keep their defaults)."""

    mass_scale: Mapping[str, float]
    com_offset: Mapping[str, tuple[float, float, float]]
    payload: Payload
    slope: Slope
    friction: float
    encoder_offset: tuple[float, ...]
    servo_gain_scale: tuple[float, ...]
    effort_scale: float
    pushes: tuple[Push, ...]


class PlantDraw(NamedTuple):
    """One trial's plant: the model errors, the sensor model and what was drawn (JSON-ready)."""

    errors: ModelErrors
    sensors: SensorModel
    noise_seed: int
    parameters: dict[str, object]


def stream(seed: int, group: str, index: int, quantity: str) -> np.random.Generator:
    """The random stream of one quantity of trial ``index`` of ``group`` (a level, or the margins)."""
    return np.random.default_rng([seed, zlib.crc32(group.encode()), index, zlib.crc32(quantity.encode())])


def draw_plant(level: ErrorLevel, nominal: Nominal, *, seed: int, group: str, index: int) -> PlantDraw:
    """Draw trial ``index`` of ``level``: the same result for the same arguments, on any machine."""

    def draw(name: str, distribution: Distribution | None, size: int | None = None) -> Any:
        if distribution is None:  # a size left open for the margins, drawn before `with_size`
            raise InvalidParameter(f"{name} has no value: the margins' bisection sets it")
        return distribution.draw(stream(seed, group, index, name), size)

    bodies, joints = list(nominal.bodies), nominal.joints
    parameters: dict[str, object] = {}
    errors: _ModelErrorArguments = {}
    scales = dict.fromkeys(bodies, 1.0)
    if level.mass_scale is not None:
        scales = dict(zip(bodies, (float(s) for s in draw("mass_scale", level.mass_scale, len(bodies)))))
        errors["mass_scale"] = parameters["mass_scale"] = scales
    if level.com_offset is not None:
        offsets = draw("com_offset", level.com_offset, 3 * len(bodies)).reshape(-1, 3)
        com_offset = {b: (float(x), float(y), float(z)) for b, (x, y, z) in zip(bodies, offsets)}
        errors["com_offset"] = com_offset
        parameters["com_offset"] = {b: list(o) for b, o in com_offset.items()}
    payload_mass = 0.0
    if level.payload is not None:
        fraction = float(draw("payload.fraction", level.payload.fraction))
        payload_mass = fraction * nominal.mass
        if payload_mass > 0:  # a margin's bisection starts from none
            errors["payload"] = Payload(payload_mass, level.payload.body, level.payload.offset)
        parameters["payload"] = {
            "fraction": fraction,
            "mass": payload_mass,
            "body": level.payload.body,
            "offset": list(level.payload.offset),
        }
    if level.slope is not None:
        angle = float(draw("slope.angle_deg", level.slope.angle_deg))
        direction = str(draw("slope.direction", level.slope.direction))
        # parsed among get_args(SlopeDirection), and checked again by Slope
        errors["slope"] = Slope(math.radians(angle), cast("SlopeDirection", direction))
        parameters["slope"] = {"angle_deg": angle, "direction": direction}
    if level.friction is not None:
        errors["friction"] = parameters["friction"] = float(draw("friction", level.friction))
    if level.effort_scale is not None:
        errors["effort_scale"] = parameters["effort_scale"] = float(draw("effort_scale", level.effort_scale))
    if level.encoder_offset_deg is not None:
        degrees = [float(v) for v in draw("encoder_offset_deg", level.encoder_offset_deg, len(joints))]
        errors["encoder_offset"] = tuple(math.radians(v) for v in degrees)
        parameters["encoder_offset_deg"] = dict(zip(joints, degrees))
    if level.servo_gain_scale is not None:
        gains = [float(v) for v in draw("servo_gain_scale", level.servo_gain_scale, len(joints))]
        errors["servo_gain_scale"] = tuple(gains)
        parameters["servo_gain_scale"] = dict(zip(joints, gains))
    if level.push is not None:
        mass = sum(nominal.bodies[b] * scales[b] for b in bodies) + payload_mass
        errors["pushes"] = (_draw_push(level.push, nominal, mass, draw, parameters),)
    sensor_values = {key: float(draw(f"sensors.{key}", d)) for key, d in level.sensors.items()}
    noise_seed = int(stream(seed, group, index, "sensors.noise").integers(2**63))
    if sensor_values:
        parameters["sensors"] = sensor_values
    return PlantDraw(ModelErrors(**errors), SensorModel(**sensor_values), noise_seed, parameters)


def _draw_push(
    spec: PushSpec, nominal: Nominal, mass: float, draw: Callable[..., Any], parameters: dict[str, object]
) -> Push:
    delta_v = float(draw("push.delta_v", spec.delta_v))
    direction = str(draw("push.direction", spec.direction))
    described: dict[str, object] = {"delta_v": delta_v, "direction": direction}
    if spec.step is not None:
        step = int(draw("push.step", spec.step))
        count = len(nominal.single_supports)
        if step > count:
            raise InvalidParameter(f"push step {step}: the walk has {count} single supports")
        time = float(nominal.single_supports[step - 1] * nominal.T)
        described["step"] = step
    else:
        time = float(draw("push.time", spec.time))
    described |= {"time": time, "body": spec.body, "duration": spec.duration, "mass": mass}
    parameters["push"] = described
    velocity = delta_v * np.asarray(PUSH_DIRECTIONS[direction])
    return Push.from_velocity(time=time, delta_v=velocity, mass=mass, body=spec.body, duration=spec.duration)
