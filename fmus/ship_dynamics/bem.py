"""The hull's hydrodynamic database by the boundary-element method (capytaine), with a cache.

FMI-free. capytaine and xarray are slow to import and are needed only to make a database, so
they are imported inside the functions that use them, never at module level.

- ``compute_database``: A(w), B(w), A(inf) of a closed hull mesh in the body frame (x forward,
  y starboard, z down, origin amidships at the waterline; docs/theory.md §1, §3.1) by
  capytaine's radiation problems, with the hull's hydrostatic stiffness;
- ``bem_mesh``: the coarse BEM mesh of the hull the ShipDynamics/Seabed hull parameters
  describe (the generated hull regenerated at the BEM panel size; a mesh file or offsets table
  used as it is, up to ``MAX_BEM_PANELS`` wetted panels);
- ``default_omegas``, ``default_panel_size``: the frequency and panel-size rules;
- ``database_for_hull``: mesh + computation + an on-disk cache keyed by the content of every
  input; ``database_from_file``: a file the user brings, with the hull's stiffness if the file
  has none.

Frames (docs/theory.md §10.1): capytaine's frame has z up and y to port; a body point
(x, y, z) is (x, -y, -z) there, a rotation by pi about x, so panel windings (outward normals)
are kept. Velocities and forces transform as vectors and angular velocities and moments as
pseudo-vectors under that proper rotation, so both map by S = diag(1, -1, -1, 1, -1, -1) and
every 6x6 coefficient matrix by S M S.
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..common.cache import cache_root
from ..common.constants import GRAVITY
from ..common.frames import points_to_z_up, rotation_body_to_earth, z_up_matrix_to_body
from ..common.hull import build_hull_mesh
from .hydro_database import HydroDatabase
from .hydro_database_files import DOF_LABELS as CAPYTAINE_DOFS
from .hydro_database_files import MissingStiffnessError, load_database
from .hydrostatics import hydrostatic_stiffness as _hull_stiffness
from .hydrostatics import hydrostatics as _hull_hydrostatics

_LOG = logging.getLogger(__name__)

#: version of the cache file layout and of the computation's settings; bump it when either
#: changes so that no old cache file is read as a new one
CACHE_FORMAT_VERSION = 2
#: highest default frequency: w_max^2 T / g = 3, where the deep-water decay over the draught of
#: the radiated wave, exp(-2 k T), is e^-6 = 0.25 % (docs/theory.md §10.2)
DEFAULT_DECAY_NUMBER = 3.0
#: default number of frequencies, equally spaced w_k = k w_max / N, k = 1..N (docs/theory.md
#: §10.2: the spacing sets the period 2 pi / dw of a retardation function computed from them)
DEFAULT_FREQUENCY_COUNT = 24
#: panels per shortest wavelength (BEM practice 6-10; docs/theory.md §10.2)
PANELS_PER_WAVELENGTH = 6.0
#: panel size at most this fraction of the draught (the girth below water needs a few panels
#: for the heave and pitch pressure distribution; docs/theory.md §10.2)
PANEL_DRAUGHT_FRACTION = 1.0 / 3.0
#: smallest k h (wavenumber x depth) at which Delhommeau's finite-depth Green function is
#: used: capytaine 3.0 refuses k h < 0.1 with its Python Prony fit, and its Fortran (Nemoh)
#: fit returns wrong numbers without an error just above (on the test hemisphere A33 at
#: k h = 0.1001 is 60 % low, right from 0.11); longer waves use FinGreen3D (Liu, Iwashita &
#: Hu 2015), docs/theory.md §10.2
DELHOMMEAU_MIN_KH = 0.12
#: a negative eigenvalue of B(w) beyond this fraction of its largest is reported (chosen
#: here: well above the rounding of the near-zero eigenvalues, well below a real error)
NEGATIVE_DAMPING_TOLERANCE = 0.01
#: fraction of panels wider than 1/8 of the shortest wavelength above which the computation
#: warns (a few such panels, the fans of a transom or a stem, are harmless)
COARSE_PANEL_FRACTION = 0.05
#: most wetted panels a BEM mesh may have: the dense complex influence matrices take
#: 2 x 16 N^2 bytes (0.8 GB at 5000) and the LU factorisation grows as N^3
MAX_BEM_PANELS = 5000


# --- frames ----------------------------------------------------------------------------------


#: the frame conversions of capytaine (z up, y to port): the one frame module's
to_capytaine_points = points_to_z_up
matrix_from_capytaine = z_up_matrix_to_body


def default_omegas(
    draught: float, *, gravity: float = GRAVITY, count: int = DEFAULT_FREQUENCY_COUNT
) -> np.ndarray:
    """Default radiation frequencies [rad/s] of a ship of ``draught`` [m]: ``count`` equal
    steps up to w_max = sqrt(DEFAULT_DECAY_NUMBER g / T), starting at one step."""
    if not (math.isfinite(draught) and draught > 0.0):
        raise ValueError(f"draught = {draught!r} m is invalid: allowed (0, inf)")
    if count < 2:
        raise ValueError(f"count = {count!r} frequencies is invalid: allowed >= 2")
    omega_max = math.sqrt(DEFAULT_DECAY_NUMBER * gravity / draught)
    return omega_max * np.arange(1, count + 1) / count


def default_panel_size(draught: float, omega_max: float, *, gravity: float = GRAVITY) -> float:
    """BEM panel size [m]: the smaller of PANEL_DRAUGHT_FRACTION T and the deep-water
    wavelength 2 pi g / w_max^2 over PANELS_PER_WAVELENGTH."""
    wavelength = 2.0 * math.pi * gravity / omega_max**2
    return min(PANEL_DRAUGHT_FRACTION * draught, wavelength / PANELS_PER_WAVELENGTH)


def wavenumber(omega: float, water_depth: float, gravity: float = GRAVITY) -> float:
    """Wavenumber k [1/m] of the dispersion relation w^2 = g k tanh(k h) (deep: w^2 / g)."""
    deep = omega**2 / gravity
    if math.isinf(water_depth):
        return deep
    k = max(deep, omega / math.sqrt(gravity * water_depth))
    for _ in range(60):  # Newton on f(k) = k tanh(k h) - w^2/g, convex: converges from above
        t = math.tanh(k * water_depth)
        step = (k * t - deep) / (t + k * water_depth * (1.0 - t * t))
        k -= step
        if abs(step) < 1e-14 * k:
            break
    return k


def _checked_omegas(omegas: Iterable[float]) -> np.ndarray:
    omega = np.asarray(list(omegas) if not isinstance(omegas, np.ndarray) else omegas, float)
    if omega.ndim != 1 or len(omega) < 2:
        raise ValueError(f"omegas: need a 1-D list of >= 2 frequencies; got shape {omega.shape}")
    bad = np.flatnonzero(~(np.isfinite(omega) & (omega > 0.0)))
    if len(bad):
        raise ValueError(
            f"omegas[{bad[0]}] = {omega[bad[0]]!r} rad/s is invalid: allowed (0, inf) "
            "(the infinite-frequency problem is always solved)"
        )
    if not np.all(np.diff(omega) > 0.0):
        raise ValueError("omegas must increase strictly")
    return omega


def _checked_depth(water_depth: float, keel: float) -> float:
    depth = float(water_depth)
    if not (depth > 0.0):
        raise ValueError(
            f"water_depth = {water_depth!r} m is invalid: allowed (0, inf] (inf: deep)"
        )
    if depth <= keel:
        raise ValueError(
            f"water_depth = {depth:g} m is invalid: the keel is at {keel:g} m below the "
            "waterline, the depth must exceed it"
        )
    return depth


# --- hydrostatic stiffness -------------------------------------------------------------------


def hull_hydrostatic_stiffness(
    vertices: np.ndarray,
    triangles: np.ndarray,
    *,
    water_density: float,
    gravity: float = GRAVITY,
    mass: float | None = None,
    centre_of_gravity: tuple[float, float, float] | None = None,
) -> np.ndarray:
    """6x6 hydrostatic stiffness of a closed hull mesh upright at the design waterline, body
    frame about the origin: the exact Jacobian of fmus/ship_dynamics/hydrostatics.py (the
    restoring ShipDynamics uses with the hull; docs/theory.md §9.4) in (heave, roll, pitch),
    zero for surge, sway and yaw.

    ``mass`` [kg] at ``centre_of_gravity`` (body frame [m]); by default the displacement on
    the vertical of the centre of buoyancy at the waterline (z_G = 0, WAMIT's convention with
    the centre of gravity at the origin: the weight adds no m g z_G to K44 and K55).
    """
    if mass is None or centre_of_gravity is None:
        props = _hull_hydrostatics(vertices, triangles, rho=water_density)
        if mass is None:
            mass = props.displacement
        if centre_of_gravity is None:
            centre_of_gravity = (props.x_b, props.y_b, 0.0)
    k3 = _hull_stiffness(
        vertices, triangles, (0.0, 0.0, 0.0), centre_of_gravity, mass, water_density, gravity
    )
    stiffness = np.zeros((6, 6))
    stiffness[2:5, 2:5] = k3
    return stiffness


# --- the BEM computation ---------------------------------------------------------------------


def _progress(total: int, enabled: bool, description: str) -> tuple[Callable[[], None], Any]:
    if not enabled:
        return (lambda: None), None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=description, unit="problem", leave=False)
    return (lambda: bar.update(1)), bar


def _is_upright(pose: tuple[float, float, float]) -> bool:
    return all(float(x) == 0.0 for x in pose)


def placed_at_pose(vertices: np.ndarray, pose: tuple[float, float, float]) -> np.ndarray:
    """Body-frame ``vertices`` placed at the pose (down, roll, pitch): R(roll, pitch) v +
    (0, 0, down), in axes parallel to the earth's with the origin at still-water level; the
    vertices themselves (not a copy) at the upright pose (0, 0, 0)."""
    if _is_upright(pose):
        return vertices
    down, roll, pitch = (float(x) for x in pose)
    rotation = rotation_body_to_earth(roll, pitch, 0.0)
    return vertices @ rotation.T + np.array([0.0, 0.0, down])


def equilibrium_pose_matrices(matrices: np.ndarray, pose: tuple[float, float, float]) -> np.ndarray:
    """6x6 matrices (..., 6, 6) about the body origin in earth-parallel axes -> body axes:
    Q^T M Q with Q = diag(R, R), R = R(roll, pitch) (a generalised velocity in earth-parallel
    axes is Q times the body one; force and moment rotate alike). Unchanged when upright."""
    if _is_upright(pose):
        return matrices
    _, roll, pitch = (float(x) for x in pose)
    rotation = rotation_body_to_earth(roll, pitch, 0.0)
    q = np.zeros((6, 6))
    q[:3, :3] = q[3:, 3:] = rotation
    return q.T @ matrices @ q


def compute_database(
    vertices: np.ndarray,
    triangles: np.ndarray,
    *,
    omegas: Iterable[float],
    water_depth: float = math.inf,
    water_density: float = 1025.0,
    gravity: float = GRAVITY,
    progress: bool = True,
    lid: bool = True,
    mass: float | None = None,
    centre_of_gravity: tuple[float, float, float] | None = None,
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> HydroDatabase:
    """Added mass A(w), radiation damping B(w) and A(inf) of a closed hull by capytaine.

    ``pose`` = (down, roll, pitch) [m, rad]: the floating equilibrium the ship oscillates
    about; the hull is placed there before it is clipped, the DOFs rotate about the body
    origin where it then lies, and every matrix is returned in body axes
    (``equilibrium_pose_matrices``). (0, 0, 0): the design waterline, unchanged.

    ``vertices (n, 3)``, ``triangles (m, 3)``: a closed, outward-wound mesh in the body frame;
    it is clipped at the free surface z = 0 here. ``omegas`` [rad/s]: finite, > 0, strictly
    increasing; the infinite-frequency problem is solved besides. ``water_depth`` [m]
    (math.inf: deep water). ``lid``: where capytaine's estimate of the first irregular frequency
    is below the highest omega, an internal waterplane lid at capytaine's
    ``lowest_lid_position`` removes the irregular frequencies up to that omega.
    Rigid-body DOFs about the body origin; every matrix in our frame (module docstring).
    The hydrostatic stiffness is ``hull_hydrostatic_stiffness`` of the same mesh (``mass``,
    ``centre_of_gravity`` as there). A tqdm bar counts the solved problems if ``progress``.
    """
    import capytaine as cpt
    from capytaine.green_functions.abstract_green_function import GreenFunctionEvaluationError

    omega = _checked_omegas(omegas)
    vertices = placed_at_pose(np.asarray(vertices, dtype=float), pose)
    triangles = np.asarray(triangles, dtype=np.int64)
    keel = float(vertices[:, 2].max())
    depth = _checked_depth(water_depth, keel)
    if not (math.isfinite(water_density) and water_density > 0.0):
        raise ValueError(f"water_density = {water_density!r} kg/m3 is invalid: allowed (0, inf)")
    stiffness = hull_hydrostatic_stiffness(
        vertices,
        triangles,
        water_density=water_density,
        gravity=gravity,
        mass=mass,
        centre_of_gravity=centre_of_gravity,
    )
    started = time.perf_counter()
    mesh = cpt.Mesh(to_capytaine_points(vertices), triangles, name="hull").immersed_part()
    if mesh.nb_faces > MAX_BEM_PANELS:
        raise ValueError(
            f"BEM mesh: {mesh.nb_faces} wetted panels, allowed at most {MAX_BEM_PANELS}: use a "
            "larger panel size or a coarser mesh"
        )
    lid_mesh = None
    plain = cpt.FloatingBody(mesh=mesh)
    if lid and plain.first_irregular_frequency_estimate(g=gravity) < float(omega[-1]):
        # a lid deep enough to push the first irregular frequency above the highest omega
        z_lid = float(mesh.lowest_lid_position(omega_max=float(omega[-1]), g=gravity))
        lid_mesh = mesh.generate_lid(z=z_lid)
        if lid_mesh.nb_faces == 0:
            lid_mesh = None
    body = cpt.FloatingBody(
        mesh=mesh,
        lid_mesh=lid_mesh,
        # about the body origin, which the pose puts at depth ``down`` (z up: -down)
        dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, -float(pose[0]))),
    )
    # at finite frequencies in finite depth Nemoh's Fortran Prony fit of the bottom images:
    # capytaine 3.0's default Python fit gives negative heave damping on the tanker at 1.5 T
    # (docs/theory.md §10.2); the Fortran fit does not do w = inf, which keeps the default
    solver = cpt.BEMSolver()
    finite_depth_solver = cpt.BEMSolver(
        green_function=cpt.Delhommeau(finite_depth_prony_decomposition_method="fortran")
    )
    # Delhommeau's finite-depth function (a Prony fit of the bottom images) is limited to
    # k h >= DELHOMMEAU_MIN_KH; the longest waves in shallow water go to FinGreen3D instead
    long_wave_solver = cpt.BEMSolver(green_function=cpt.FinGreen3D())
    long_waves = 0
    frequencies = [*omega, math.inf]
    added = np.zeros((len(frequencies), 6, 6))
    damping = np.zeros((len(frequencies), 6, 6))
    tick, bar = _progress(6 * len(frequencies), progress, "BEM radiation problems")
    shortest = 2.0 * math.pi / float(wavenumber(float(omega[-1]), depth, gravity))
    # BEM practice (capytaine's own check): panel radius at most 1/8 of the wavelength
    coarse = float(np.mean(mesh.faces_radiuses > shortest / 8.0))
    if coarse > COARSE_PANEL_FRACTION:
        _LOG.warning(
            "BEM mesh: %.0f %% of the panels are wider than 1/8 of the shortest wavelength "
            "(%.3g m at %.3g rad/s): the highest frequencies are under-resolved",
            100.0 * coarse,
            shortest,
            float(omega[-1]),
        )
    # capytaine checks that for every problem and warns each time; checked once above instead
    capytaine_log = logging.getLogger("capytaine")
    level = capytaine_log.level
    capytaine_log.setLevel(logging.ERROR)
    try:
        for k, w in enumerate(frequencies):
            for j, dof in enumerate(CAPYTAINE_DOFS):
                problem = cpt.RadiationProblem(
                    body=body,
                    omega=w,
                    radiating_dof=dof,
                    water_depth=depth,
                    rho=water_density,
                    g=gravity,
                )
                long_wave = (
                    math.isfinite(depth)
                    and math.isfinite(w)
                    and wavenumber(w, depth, gravity) * depth < DELHOMMEAU_MIN_KH
                )
                chosen = solver
                if math.isfinite(depth) and math.isfinite(w):
                    chosen = long_wave_solver if long_wave else finite_depth_solver
                try:
                    result = chosen.solve(problem, keep_details=False)
                except GreenFunctionEvaluationError:
                    # Delhommeau's Prony fit can also fail just above its k h limit
                    result = long_wave_solver.solve(problem, keep_details=False)
                    long_wave = True
                long_waves += long_wave
                for i, influenced in enumerate(CAPYTAINE_DOFS):
                    # capytaine: force on DOF i from motion of DOF j is A_ij (row i, column j)
                    added[k, i, j] = result.added_mass[influenced]
                    damping[k, i, j] = result.radiation_damping[influenced]
                tick()
    finally:
        capytaine_log.setLevel(level)
        if bar is not None:
            bar.close()
    elapsed = time.perf_counter() - started
    added, damping = matrix_from_capytaine(added), matrix_from_capytaine(damping)
    added, damping = (
        equilibrium_pose_matrices(added, pose),
        equilibrium_pose_matrices(damping, pose),
    )
    # radiated power is never negative: B(w) must be positive semi-definite; report where the
    # BEM breaks that by more than NEGATIVE_DAMPING_TOLERANCE of the largest eigenvalue
    eig = np.linalg.eigvalsh(0.5 * (damping[:-1] + damping[:-1].transpose(0, 2, 1)))
    scale = np.abs(eig).max(initial=0.0)
    negative = [
        float(w) for w, e in zip(omega, eig) if e.min() < -NEGATIVE_DAMPING_TOLERANCE * scale
    ]
    if negative:
        _LOG.warning(
            "BEM: radiation damping not positive semi-definite at %d of %d frequencies "
            "(%.3g to %.3g rad/s): the coefficients there are numerical artefacts",
            len(negative),
            len(omega),
            negative[0],
            negative[-1],
        )
    lid_faces = 0 if lid_mesh is None else lid_mesh.nb_faces
    return HydroDatabase(
        omega=omega,
        added_mass=added[:-1],
        radiation_damping=damping[:-1],
        added_mass_infinite=added[-1],
        hydrostatic_stiffness=stiffness,
        water_depth=math.inf if math.isinf(depth) else depth,
        water_density=float(water_density),
        source=(
            f"capytaine {cpt.__version__} BEM: {mesh.nb_faces} hull panels, {lid_faces} lid "
            f"panels, {len(omega)} frequencies {omega[0]:.4g}-{omega[-1]:.4g} rad/s + inf, "
            f"water depth {'inf' if math.isinf(depth) else f'{depth:g} m'}, "
            f"{elapsed:.1f} s"
        ),
        extra={
            "hull_panels": int(mesh.nb_faces),
            "lid_panels": int(lid_faces),
            "compute_seconds": float(elapsed),
            "fingreen3d_problems": int(long_waves),
            "negative_damping_omegas": negative,
            "gravity": float(gravity),
        },
    )


# --- the hull's BEM mesh ---------------------------------------------------------------------


def bem_mesh(
    parameters: Mapping[str, Any],
    panel_size: float | None = None,
    *,
    omega_max: float | None = None,
    gravity: float = GRAVITY,
) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, triangles) of the BEM mesh of the hull ``parameters`` describe (the
    ShipDynamics/Seabed hull parameters, ``HULL_KEYS``), body frame.

    A generated hull is regenerated with ``mesh_resolution`` = ``panel_size`` [m] (default
    ``default_panel_size`` at ``omega_max``, default the highest of ``default_omegas``). A
    ``hull_mesh_file`` or ``hull_offsets_file`` is used as it is (an offsets table is coarse by
    nature; a mesh file is the user's own discretisation); its wetted panels are checked
    against ``MAX_BEM_PANELS`` where the BEM clips it.
    """
    draught = float(parameters["draught"])
    if panel_size is None:
        if omega_max is None:
            omega_max = float(default_omegas(draught, gravity=gravity)[-1])
        panel_size = default_panel_size(draught, omega_max, gravity=gravity)
    if not (math.isfinite(panel_size) and panel_size > 0.0):
        raise ValueError(f"panel_size = {panel_size!r} m is invalid: allowed (0, inf)")
    p = dict(parameters)
    if not (str(p.get("hull_mesh_file") or "") or str(p.get("hull_offsets_file") or "")):
        p["mesh_resolution"] = float(panel_size)
    mesh = build_hull_mesh(p)
    return mesh.vertices, mesh.triangles


# --- cache -----------------------------------------------------------------------------------


def default_cache_dir() -> Path:
    """``hydrodynamics`` under the cache root (``fmus.common.cache.cache_root``)."""
    return cache_root() / "hydrodynamics"


def _capytaine_version() -> str:
    from importlib.metadata import version

    return version("capytaine")


def cache_key(
    vertices: np.ndarray,
    triangles: np.ndarray,
    omegas: np.ndarray,
    *,
    water_depth: float,
    water_density: float,
    gravity: float,
    lid: bool = True,
    capytaine_version: str | None = None,
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> str:
    """SHA-256 (hex) of everything the BEM result depends on: the mesh's bytes, the
    frequencies, depth, density, gravity, the lid setting, capytaine's version and
    ``CACHE_FORMAT_VERSION``."""
    digest = hashlib.sha256()
    digest.update(f"groundsim-hydro-database-v{CACHE_FORMAT_VERSION}\n".encode())
    digest.update(f"capytaine {capytaine_version or _capytaine_version()}\n".encode())
    for name, array in (
        ("vertices", np.ascontiguousarray(vertices, dtype="<f8")),
        ("triangles", np.ascontiguousarray(triangles, dtype="<i8")),
        ("omegas", np.ascontiguousarray(omegas, dtype="<f8")),
    ):
        digest.update(f"{name} {array.shape}\n".encode())
        digest.update(array.tobytes())
    for name, value in (
        ("water_depth", float(water_depth)),
        ("water_density", float(water_density)),
        ("gravity", float(gravity)),
    ):
        digest.update(f"{name} {value!r}\n".encode())
    digest.update(f"lid {bool(lid)}\n".encode())
    if not _is_upright(pose):  # the upright pose keeps the keys written before poses were
        digest.update(f"pose {tuple(float(x) for x in pose)!r}\n".encode())
    return digest.hexdigest()


_CACHE_ARRAYS = ("omega", "added_mass", "radiation_damping", "added_mass_infinite")


def _write_cache(path: Path, key: str, db: HydroDatabase) -> None:
    """Write atomically: a temporary file in the same folder, then os.replace."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(
                f,
                key=np.array(key),
                source=np.array(db.source),
                water_depth=np.array(db.water_depth),
                water_density=np.array(db.water_density),
                hydrostatic_stiffness=db.hydrostatic_stiffness,
                **{name: getattr(db, name) for name in _CACHE_ARRAYS},
            )
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _read_cache(path: Path, key: str) -> HydroDatabase | None:
    """The database in ``path`` if it is whole and was written for ``key``; else None (a
    missing, truncated, foreign or inconsistent file is recomputed, never trusted)."""
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            if str(data["key"]) != key:
                return None
            return HydroDatabase(
                **{name: np.array(data[name]) for name in _CACHE_ARRAYS},
                hydrostatic_stiffness=np.array(data["hydrostatic_stiffness"]),
                water_depth=float(data["water_depth"]),
                water_density=float(data["water_density"]),
                source=f"{data['source']} (cached {path.name})",
                extra={"cache_file": str(path)},
            )
    except Exception:  # any unreadable or inconsistent content: recompute
        return None


def database_for_hull(
    parameters: Mapping[str, Any],
    *,
    water_depth: float = math.inf,
    omegas: Iterable[float] | None = None,
    panel_size: float | None = None,
    progress: bool = True,
    cache_dir: str | Path | None = None,
    gravity: float = GRAVITY,
) -> HydroDatabase:
    """The hydrodynamic database of the hull ``parameters`` describe (ShipDynamics' complete
    parameters: the hull parameters, ``draught``, and ``water_density``; ``mass``, ``x_g``,
    ``z_g`` for the stiffness where present), from the cache or computed and cached.

    ``omegas`` default ``default_omegas(draught)``; ``panel_size`` default
    ``default_panel_size`` at the highest omega. The cache file is
    ``<cache_dir>/<sha256>.npz`` (``default_cache_dir()`` unless given); the key covers the BEM
    mesh bytes, the omegas, depth, density, gravity and capytaine's version. The hydrostatic
    stiffness is not cached: it is recomputed each time on the full-resolution hull (the hull
    ShipDynamics' restoring uses) with the ship's mass and centre of gravity, in milliseconds.
    """
    draught = float(parameters["draught"])
    water_density = float(parameters.get("water_density", 1025.0))
    omega = default_omegas(draught, gravity=gravity) if omegas is None else _checked_omegas(omegas)
    vertices, triangles = bem_mesh(
        parameters, panel_size, omega_max=float(omega[-1]), gravity=gravity
    )
    depth = _checked_depth(water_depth, float(vertices[:, 2].max()))
    # the floating equilibrium the ship oscillates about (0 unless the scenario's loader found
    # a trimmed or heeled equilibrium on the hull, docs/theory.md §9.9): its wetted surface
    pose = (
        float(parameters.get("equilibrium_down", 0.0)),
        float(parameters.get("equilibrium_roll", 0.0)),
        float(parameters.get("equilibrium_pitch", 0.0)),
    )
    key = cache_key(
        vertices,
        triangles,
        omega,
        water_depth=depth,
        water_density=water_density,
        gravity=gravity,
        pose=pose,
    )
    folder = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    path = folder / f"{key}.npz"
    db = _read_cache(path, key)
    if db is None:
        db = compute_database(
            vertices,
            triangles,
            omegas=omega,
            water_depth=depth,
            water_density=water_density,
            gravity=gravity,
            progress=progress,
            pose=pose,
        )
        _write_cache(path, key, db)
        db = replace(db, extra={**db.extra, "cache_file": str(path), "cache_hit": False})
    else:
        db = replace(db, extra={**db.extra, "cache_hit": True})
    return replace(db, hydrostatic_stiffness=ship_stiffness(parameters, gravity=gravity))


def ship_stiffness(parameters: Mapping[str, Any], *, gravity: float = GRAVITY) -> np.ndarray:
    """``hull_hydrostatic_stiffness`` of the full-resolution hull of ``parameters`` (the one
    ShipDynamics' hull restoring uses), with its ``mass`` at (``x_g``, 0, ``z_g``) where the
    parameters give them, else the defaults of ``hull_hydrostatic_stiffness``."""
    hull = build_hull_mesh(parameters)
    mass = parameters.get("mass")
    has_g = "x_g" in parameters and "z_g" in parameters
    centre = (float(parameters["x_g"]), 0.0, float(parameters["z_g"])) if has_g else None
    return hull_hydrostatic_stiffness(
        hull.vertices,
        hull.triangles,
        water_density=float(parameters.get("water_density", 1025.0)),
        gravity=gravity,
        mass=None if mass is None else float(mass),
        centre_of_gravity=centre,
    )


def database_from_file(
    path: str | Path,
    parameters: Mapping[str, Any] | None = None,
    **options: Any,
) -> HydroDatabase:
    """A database file the user brings (``hydro_database_files.load_database``; ``options``
    pass to it). A file without hydrostatic stiffness takes ``ship_stiffness(parameters)``;
    without ``parameters`` such a file is refused, naming it."""
    if parameters is not None and "hydrostatic_stiffness" not in options:
        try:
            return load_database(path, **options)
        except MissingStiffnessError:
            return load_database(path, hydrostatic_stiffness=ship_stiffness(parameters), **options)
    return load_database(path, **options)
