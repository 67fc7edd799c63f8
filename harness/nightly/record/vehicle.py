"""The 3D vehicle of one source over time: road, springs, axles, points, rigid bodies.

Drawing frame: **x points to the front** (the direction of travel, as in ``mjcf/half_car.xml``),
z up, y to the left: a model offset ``x`` (positive rearwards, the paper's convention) is drawn
at ``-x``. The camera looks from the vehicle's right side (-y), so the vehicle drives to the
right of the screen, as in MuJoCo's viewer of the MJCF. Drawing heights are nominal, not model
data: road at 0, point-mass bodies (axles) at ``AXLE_HEIGHT``, rigid bodies at
``BODY_HEIGHT``. Vertical motion is exaggerated by the recording's vertical scale.
"""

from __future__ import annotations

import math

import numpy as np
import rerun as rr

from harness.analysis.response import Response
from harness.model.description import BodyKind, Model, Motion
from harness.model.kinematics import point_motion
from harness.nightly.record.signals import join

__all__ = ["ANIMATION_RATE_HZ", "AXLE_HEIGHT", "BODY_HEIGHT", "ROAD_ENTITY", "drawable",
           "frames", "log_road", "log_vehicle", "pitch_quaternion", "road_surface",
           "view_span"]

#: Largest frame rate of the 3D animation [1/s]: a display rate (one frame per 20 ms, a 50 Hz
#: screen's refresh), four frames per cycle of wheel hop (~12 Hz), a twentieth of the frames of a
#: 1 kHz response; the series keep every sample.
ANIMATION_RATE_HZ = 50.0
#: The road's entity: drawn once, from the reference (the sources' road inputs agree to
#: 1e-7 of their peak, and the Road inputs tab shows each as its source applied it).
ROAD_ENTITY = "/vehicle/road"
#: Nominal drawing heights [m] (not model data): hubs of point-mass bodies and rigid bodies.
AXLE_HEIGHT = 0.35
BODY_HEIGHT = 0.9
#: Drawing sizes [m]: box height and width of a rigid body, axle ball radius, road overhang
#: beyond the outermost wheels (a wheelbase of road either side would shrink the vehicle).
_BOX_HEIGHT = 0.35
_BOX_WIDTH = 0.8
_AXLE_RADIUS = 0.12
_ROAD_OVERHANG = 1.0
_ROAD_SAMPLES = 61
_ROAD_RADIUS = 0.012
#: A road point this close to the segment between its neighbours [m, drawn] is left out: the
#: road is flat, or a straight ramp, there; a rounding error's size, far below a pixel.
_ROAD_COLLINEAR_M = 1e-9
#: Line radius of springs and dampers, point radius of attachment points [m].
_ELEMENT_RADIUS = 0.01
_POINT_RADIUS = 0.03
_ROAD_COLOUR = (128, 128, 128)


def frames(t: np.ndarray) -> np.ndarray:
    """Indices of the animation frames: every sample, decimated to <= ANIMATION_RATE_HZ."""
    if len(t) < 2:
        return np.arange(len(t))
    step = float(t[1] - t[0])
    stride = max(1, math.ceil(1.0 / (ANIMATION_RATE_HZ * step) - 1e-9))
    return np.arange(0, len(t), stride)


def view_span(model: Model) -> tuple[float, float]:
    """Drawn x of the rearmost and the foremost wheel [m]."""
    xs = [-model.evaluate(i.x, model.values) for i in model.inputs] or [0.0]
    return min(xs), max(xs)


class _Geometry:
    """Where the model's points are drawn, per frame, for one response."""

    def __init__(self, model: Model, response: Response, at: np.ndarray, scale: float) -> None:
        self.model = model
        self.scale = scale
        index = {name: j for j, name in enumerate(response.coordinates)}
        coords = {(c.body, c.motion): c.name for c in model.coordinates}
        q = response.q[at]
        self.heave = {b.name: q[:, index[coords[(b.name, Motion.HEAVE)]]] for b in model.bodies}
        self.pitch = {b.name: (q[:, index[coords[(b.name, Motion.PITCH)]]]
                               if b.kind is BodyKind.RIGID else None) for b in model.bodies}
        u_index = {name: k for k, name in enumerate(response.inputs)}
        self.u = {i.name: response.u[at, u_index[i.name]] for i in model.inputs}
        self.input_x = {i.name: model.evaluate(i.x, model.values) for i in model.inputs}
        self.body_x = {b.name: model.evaluate(b.x, model.values) for b in model.bodies}

    def point(self, name: str) -> np.ndarray:
        """Drawn positions of a point, shape (nframes, 3)."""
        p = self.model.point(name)
        offset = self.model.evaluate(p.x, self.model.values)
        if p.input is not None:
            x, z = self.input_x[p.input] + offset, self.scale * self.u[p.input]
        else:
            body = self.model.body(p.body)
            x = self.body_x[body.name] + offset
            base = BODY_HEIGHT if body.kind is BodyKind.RIGID else AXLE_HEIGHT
            z = base + self.scale * point_motion(self.heave[body.name], offset,
                                                 self.pitch[body.name])
        out = np.zeros((len(z), 3))
        out[:, 0], out[:, 2] = -x, z
        return out


def road_surface(model: Model, response: Response, at: np.ndarray, scale: float,
                 speed: float | None) -> np.ndarray:
    """The road surface under the vehicle per frame, shape (nframes, k, 3), drawn x.

    With a forward ``speed`` [m/s] the road point now at x passed (or will pass) wheel k at
    ``t - (x - x_k) / v``: it is read from the nearest wheel whose history covers that time.
    Without one it is the polyline through the contact points, flat fore and aft.
    """
    u_index = {name: k for k, name in enumerate(response.inputs)}
    wheels = sorted((model.evaluate(i.x, model.values), u_index[i.name])
                    for i in model.inputs if i.name in u_index)
    xs_all = [x for x, _ in wheels] or [0.0]
    x = np.union1d(np.linspace(min(xs_all) - _ROAD_OVERHANG, max(xs_all) + _ROAD_OVERHANG,
                               _ROAD_SAMPLES), xs_all)  # through every contact point
    t = response.t[at]
    z = np.zeros((len(at), len(x)))
    if wheels and speed is not None:
        best = np.full(z.shape, np.inf)
        for xk, k in wheels:
            tau = t[:, None] - (x[None, :] - xk) / speed
            covered = (tau >= response.t[0]) & (tau <= response.t[-1])
            dist = np.where(covered, np.abs(x - xk)[None, :], np.inf)
            take = dist < best
            z = np.where(take, np.interp(tau, response.t, response.u[:, k]), z)
            best = np.where(take, dist, best)
    elif wheels:
        xk = np.array([xw for xw, _ in wheels])
        uk = response.u[at][:, [k for _, k in wheels]]
        z = np.stack([np.interp(x, xk, row) for row in uk])
    out = np.zeros((len(at), len(x), 3))
    out[:, :, 0] = -x[None, :]
    out[:, :, 2] = scale * z
    return out


def drawable(model: Model, response: Response) -> bool:
    """Whether ``response`` has every coordinate and input of ``model``."""
    return (set(model.coordinate_names) <= set(response.coordinates)
            and set(model.input_names) <= set(response.inputs))


def log_vehicle(rec: rr.RecordingStream, model: Model, source: str, response: Response,
                colour, scale: float, speed: float | None, written: set[str]) -> None:
    """The vehicle of one source under ``/vehicle/{source}``, one frame per animation step:
    ``elements`` (springs and dampers, straight lines), ``points`` (the axles' balls and the
    attachment points), each rigid body's transform with its static box."""
    if not drawable(model, response):
        return  # a source that lacks a coordinate or input cannot be drawn
    at = frames(response.t)
    geo = _Geometry(model, response, at, scale)
    times = [rr.TimeColumn("sim_time", duration=response.t[at])]
    nf = len(at)
    root = join("vehicle", source)
    if "/vehicle" not in written:  # once: every source is drawn in the one frame of /vehicle
        rec.log("/vehicle", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        written.add("/vehicle")

    if model.elements:  # straight lines: a zigzag would cost 7 times the bytes
        a = np.stack([geo.point(e.a) for e in model.elements], axis=1)  # (nf, ne, 3)
        b = np.stack([geo.point(e.b) for e in model.elements], axis=1)
        strips = np.stack([a, b], axis=2).reshape(nf * len(model.elements), 2, 3)
        _send(rec, root + "/elements", times, rr.LineStrips3D.columns(
            strips=strips, colors=_each(colour, len(strips)),
            radii=np.full(len(strips), _ELEMENT_RADIUS)), len(model.elements), written)

    # the axles (balls) and the attachment points, one entity: a point at a point mass's
    # centre is inside its ball and not drawn again
    axles = [b for b in model.bodies if b.kind is BodyKind.POINT_MASS]
    hidden = {b.name for b in axles}
    points = [p for p in model.points
              if not (p.body in hidden and model.evaluate(p.x, model.values) == 0.0)]
    drawn = [np.column_stack([-np.full(nf, geo.body_x[b.name]), np.zeros(nf),
                              AXLE_HEIGHT + scale * geo.heave[b.name]]) for b in axles]
    drawn += [geo.point(p.name) for p in points]
    if drawn:
        pos = np.stack(drawn, axis=1).reshape(-1, 3)  # (nf x (axles + points), 3)
        radii = np.tile([_AXLE_RADIUS] * len(axles) + [_POINT_RADIUS] * len(points), nf)
        _send(rec, root + "/points", times, rr.Points3D.columns(
            positions=pos, colors=_each(colour, len(pos)), radii=radii), len(drawn), written)

    for body in model.bodies:
        if body.kind is BodyKind.RIGID:
            _log_rigid_body(rec, model, root, body, geo, times, colour, scale, written)


def _each(colour, n: int) -> np.ndarray:
    """``colour`` (RGB) for each of ``n`` items, shape (n, 3)."""
    return np.tile(np.asarray(colour, dtype=np.uint8), (n, 1))


def _send(rec, entity: str, times, columns, per_frame: int, written: set[str]) -> None:
    """One ``send_columns`` of ``per_frame`` items per animation frame, style included (a
    static style row would be a chunk of its own, several kB against its few bytes)."""
    count = len(times[0].times)
    rec.send_columns(entity, indexes=times, columns=columns.partition([per_frame] * count))
    written.add(entity)


def log_road(rec: rr.RecordingStream, model: Model, response: Response, scale: float,
             speed: float | None, written: set[str]) -> None:
    """The road under the vehicle at ``ROAD_ENTITY``, one frame per animation step, from
    ``response`` (the reference's inputs)."""
    if not drawable(model, response):
        return
    at = frames(response.t)
    strips = [_bends(frame) for frame in road_surface(model, response, at, scale, speed)]
    _send(rec, ROAD_ENTITY, [rr.TimeColumn("sim_time", duration=response.t[at])],
          rr.LineStrips3D.columns(strips=strips, colors=_each(_ROAD_COLOUR, len(strips)),
                                  radii=np.full(len(strips), _ROAD_RADIUS)), 1, written)


def _bends(polyline: np.ndarray) -> np.ndarray:
    """``polyline`` (shape (k, 3), x increasing or decreasing, y = 0) without the points that
    lie on the segment between their neighbours: the same line, fewer bytes (a flat road
    is two points)."""
    x, z = polyline[:, 0], polyline[:, 2]
    if len(x) < 3:
        return polyline
    chord = z[:-2] + (z[2:] - z[:-2]) * (x[1:-1] - x[:-2]) / (x[2:] - x[:-2])
    keep = np.concatenate([[True], np.abs(z[1:-1] - chord) > _ROAD_COLLINEAR_M, [True]])
    return polyline[keep]


def pitch_quaternion(pitch: np.ndarray) -> np.ndarray:
    """The drawn rotation of a body pitched by ``pitch`` [rad] (positive: rear up), xyzw.

    A point at model offset x (drawn at X = -x) rises by x pitch = -X pitch; a rotation by
    phi about +y moves it by -X sin(phi): phi = atan(pitch). Shape (n, 4).
    """
    phi = np.arctan(np.asarray(pitch, dtype=float))
    zero = np.zeros_like(phi)
    return np.column_stack([zero, np.sin(phi / 2), zero, np.cos(phi / 2)])


def _log_rigid_body(rec, model: Model, root: str, body, geo: _Geometry, times,
                    colour, scale: float, written: set[str]) -> None:
    """A rigid body: a ``Transform3D`` per frame (heave and pitch) and a static box in its
    frame, on the same entity (an entity's transform places its own data; a child entity
    for the box, and a label on it, would each cost a few kB of footer in every file: hovering
    the box names its entity, ``/vehicle/{source}/{body}``)."""
    entity = root + join(body.name)
    translation = np.zeros((len(geo.heave[body.name]), 3))
    translation[:, 0] = -geo.body_x[body.name]
    translation[:, 2] = BODY_HEIGHT + scale * geo.heave[body.name]
    quaternion = pitch_quaternion(scale * geo.pitch[body.name])
    rec.send_columns(entity, indexes=times,
                     columns=rr.Transform3D.columns(translation=translation,
                                                    quaternion=quaternion))
    xs = [-model.evaluate(p.x, model.values) for p in model.points if p.body == body.name]
    xs = xs or [-0.5, 0.5]
    lo, hi = min(xs) - 0.3, max(xs) + 0.3
    rec.log(entity, rr.Boxes3D(
        centers=[((lo + hi) / 2, 0.0, _BOX_HEIGHT / 2)],
        half_sizes=[((hi - lo) / 2, _BOX_WIDTH / 2, _BOX_HEIGHT / 2)], colors=[colour]),
            static=True)
    written.add(entity)
