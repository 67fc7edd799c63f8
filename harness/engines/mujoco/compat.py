"""What differs between the MuJoCo releases the adapter supports (3.2.x .. 4.x), in one place.

The adapter calls these instead of the differing API:

- ``compiler``: the spec's compiler options (``degree``, ``inertiafromgeom``, ...), grouped in
  ``spec.compiler`` from 3.2.5 on, attributes of the spec itself before;

- ``element``: an element of a spec by name; ``spec.body(name)`` / ``joint`` / ``site`` /
  ``tendon`` from 3.3.0 on, before only ``find_body`` / ``find_site`` (and no look-up of
  joints or tendons: the spec's lists are searched);
- ``defaults``: the spec's main default class, ``spec.default`` from 3.3.0 on, a method
  (``spec.default()``) before;

- ``tendon_coefficient``: a tendon's stiffness / damping in an ``MjSpec`` is a 3-coefficient
  polynomial from MuJoCo 4 on (assigning a scalar raises), a scalar before;
- ``save_inertial``: the exported MJCF must keep every body's inertial (the generated model
  has geoms for drawing only; loaded without inertials MuJoCo would take the masses from
  them): ``MjsCompiler.saveinertial`` where the release has it, else each body's
  ``explicitinertial`` (3.3.x, which also leaves ``inertiafromgeom`` out of the export);
- ``integrator``: the ``mjtIntegrator`` value of an integrator's name, ``None`` where the
  release has no such integrator (``discrete``: 3.2.4 has none, 3.17.0 has it);
- ``full_mass``: ``mj_fullM(m, d, dst)`` from 3.10 on, ``mj_fullM(m, dst, d.qM)`` before;
- ``disable_springs``: ``mjDSBL_SPRING`` where the release has it (3.3.x has only
  ``mjDSBL_PASSIVE``, which would drop the dampers and gravity compensation as well); before,
  the model's joint and tendon stiffnesses are zeroed instead, which is what the flag does;
- ``tendon_jacobian``: the dense (ntendon, nv) tendon Jacobian; ``d.ten_J`` is dense up to
  3.3.x and sparse from then on, its sparsity in the model (``m.ten_J_rownnz``, ...).
"""

from __future__ import annotations

import re

import mujoco
import numpy as np

__all__ = ["VERSION", "compiler", "defaults", "disable_springs", "element", "full_mass",
           "integrator", "save_inertial", "tendon_coefficient", "tendon_jacobian"]


def _version(text: str) -> tuple[int, ...]:
    """``"3.2.4"`` -> (3, 2, 4); suffixes such as ``rc1`` or ``.dev0`` are ignored."""
    return tuple(int(part) for part in re.findall(r"\d+", text)[:3])


#: The installed MuJoCo release, e.g. (4, 2, 0).
VERSION = _version(mujoco.__version__)


def compiler(spec: mujoco.MjSpec):
    """The object holding the compiler options of ``spec`` (``MjsCompiler``, or the spec)."""
    return getattr(spec, "compiler", spec)


def defaults(spec: mujoco.MjSpec):
    """The main default class (``MjsDefault``) of ``spec``."""
    main = spec.default
    return main() if callable(main) else main


def element(spec: mujoco.MjSpec, kind: str, name: str):
    """The ``kind`` (``"body"``, ``"joint"``, ``"site"``, ``"tendon"``) named ``name``, or None."""
    lookup = getattr(spec, kind, None)
    if callable(lookup):
        return lookup(name)
    find = getattr(spec, f"find_{kind}", None)
    if find is not None:
        return find(name)
    return next((e for e in getattr(spec, f"{kind}s") if e.name == name), None)


def _polynomial_tendons() -> bool:
    """Whether ``MjsTendon.stiffness`` takes a polynomial's coefficients (MuJoCo 4)."""
    return np.ndim(defaults(mujoco.MjSpec()).tendon.stiffness) > 0


_POLYNOMIAL = _polynomial_tendons()


def tendon_coefficient(value: float):
    """A tendon's linear stiffness [N/m] or damping [N s/m] as this release's spec takes it."""
    return [float(value), 0.0, 0.0] if _POLYNOMIAL else float(value)


def save_inertial(spec: mujoco.MjSpec) -> None:
    """Have ``spec.to_xml()`` write the inertial of every body of ``spec`` (call it last)."""
    options = compiler(spec)
    if hasattr(options, "saveinertial"):
        options.saveinertial = True
        return
    for body in spec.bodies:
        if body.name != "world":
            body.explicitinertial = True


def integrator(name: str):
    """``mujoco.mjtIntegrator.mjINT_<NAME>``, or None where this release has no such one."""
    return getattr(mujoco.mjtIntegrator, f"mjINT_{name.upper()}", None)


def _full_m_takes_data() -> bool:
    doc = mujoco.mj_fullM.__doc__ or ""
    return "MjData" in doc.split("->")[0]


_FULL_M_TAKES_DATA = _full_m_takes_data()


def full_mass(m: mujoco.MjModel, d: mujoco.MjData, dst: np.ndarray) -> None:
    """Fill ``dst`` (nv, nv) with the dense mass matrix of the state in ``d``."""
    if _FULL_M_TAKES_DATA:
        mujoco.mj_fullM(m, d, dst)
    else:
        mujoco.mj_fullM(m, dst, d.qM)


def disable_springs(m: mujoco.MjModel) -> None:
    """Switch off every joint and tendon spring of ``m`` (a copy the caller owns)."""
    flag = getattr(mujoco.mjtDisableBit, "mjDSBL_SPRING", None)
    if flag is not None:
        m.opt.disableflags |= flag
    else:
        m.jnt_stiffness[:] = 0.0
        m.tendon_stiffness[:] = 0.0


def tendon_jacobian(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """The tendon Jacobian (ntendon, nv) of the state in ``d`` (after the position stage)."""
    moment = np.zeros((m.ntendon, m.nv))
    sparsity = m if hasattr(m, "ten_J_rownnz") else d
    jac = np.asarray(d.ten_J)
    if sparsity is d and jac.size == m.ntendon * m.nv:
        moment[:] = jac.reshape(m.ntendon, m.nv)
    else:
        mujoco.mju_sparse2dense(moment, jac.ravel(), sparsity.ten_J_rownnz,
                                sparsity.ten_J_rowadr, sparsity.ten_J_colind)
    return moment
