"""Calibration of the material functions F_z = g(G) and F_t = f(u) (eq. 2).

As in the lab, the elements are pressed with known loads, the images rendered and
processed, and the curves read off as piecewise-linear functions through the
averaged calibration points, one curve per element (the real elements' rubber
differs; here the curves also absorb each element's small pixel-grid effects).
Pressing all elements at once is equivalent to pressing each in turn: their
windows are disjoint, so one element's spot never reaches another's window.

* Normal: loads on a geometric grid of CALIBRATED_NORMAL_N (1 mN - 2 N, 60
  loads, ~14 % apart), no shear; g passes through (0, 0) and the mean G at each
  load. The grid starts just above the detection limit (~0.72 mN: a lighter
  load reads G = 0, so it cannot be a knot; between the limit and 1 mN g
  follows the segment from (0, 0), within 0.1 mN) and is dense enough for the
  bend of G(F_z) where the tip caps come into optical contact (the first few
  mN, optics.py): the old grid from 50 mN interpolated every lightly loaded
  element, and so a distributed patch's total, 5-10 % high.
* Shear: at normal load SHEAR_CALIBRATION_NORMAL_N, shear along x_E, then y_E,
  on a grid over +-CALIBRATED_SHEAR_N (1 N); f is read off per element and per
  axis through the mean centroid at each load, so it takes the centroid itself
  (its zero-shear knot is the element's rest centroid) and needs no symmetry.
Beyond the last point each curve continues its last segment (less accurate).
"""

from __future__ import annotations

import dataclasses
import json
import pathlib

import numpy as np

from tactile_drake.sensor.camera import OpticsParams
from tactile_drake.sensor.dome import DomeLayout
from tactile_drake.sensor.image_processing import process_image
from tactile_drake.sensor.kernels.windows import calibrated_forces
from tactile_drake.sensor.optics import render_image

FORMAT = "tactile_drake sensor calibration"
VERSION = 1
DEFAULT_PATH = pathlib.Path(__file__).resolve().parent.parent / "data" / "calibration.json"
CALIBRATED_NORMAL_N = (0.001, 2.0)
CALIBRATED_SHEAR_N = 1.0
SHEAR_CALIBRATION_NORMAL_N = 1.0
LAYOUT_FIELDS = ("radius_m", "ring_polar_deg", "ring_counts", "ring_phase_deg",
                 "footprint_diameter_m")


class RowCurves:
    """N piecewise-linear curves y_i(x) through knots (x_knots[i], y_knots[i]),
    evaluated one x per curve, extending the end segments linearly.

    The rows' knots are shifted apart by a per-row offset into one sorted array,
    so a single searchsorted finds every row's segment (a vectorised interp). A
    sample evaluates these arrays in kernels.windows.calibrated_forces; calling the curves
    (normal_force, shear_force) is the numpy form the tests check that kernel against.
    """

    def __init__(self, x_knots, y_knots):
        x_knots = np.asarray(x_knots, dtype=float)
        y_knots = np.broadcast_to(np.asarray(y_knots, dtype=float), x_knots.shape)
        self.n, self.k = x_knots.shape
        self.x_knots = x_knots.ravel()
        self.y_knots = y_knots.ravel()
        slope = np.diff(y_knots, axis=1) / np.diff(x_knots, axis=1)
        self.slope = np.concatenate([slope, slope[:, -1:]], axis=1).ravel()
        self.offset = 2.0 * (np.ptp(x_knots) + 1.0) * np.arange(self.n)
        self.shifted = (x_knots + self.offset[:, None]).ravel()
        self.first = self.k * np.arange(self.n)
        self.last = self.first + (self.k - 2)
        # Each segment as y = intercept + slope x (one gather less per call).
        self.intercept = self.y_knots - self.slope * self.x_knots

    def __call__(self, x):
        """x: (N,) -> (N,), one x per curve; NaN in, NaN out."""
        x = np.asarray(x, dtype=float)
        # x beyond its row's knots lands in a neighbouring row's range, and the
        # clip then selects the row's own end segment: extrapolation is correct.
        j = np.searchsorted(self.shifted, x + self.offset)
        j -= 1
        np.maximum(j, self.first, out=j)  # (np.clip is several times slower)
        np.minimum(j, self.last, out=j)
        y = np.take(self.slope, j)
        y *= x
        y += np.take(self.intercept, j)
        return y


@dataclasses.dataclass(frozen=True, eq=False)
class Calibration:
    """Per-element material functions (N elements).

    Attributes:
        optics, layout: what the calibration was made for.
        normal_F_knots: (K,) calibration normal loads, starting at 0 [N].
        normal_G_knots: (N, K) mean G at those loads [grey level * mm^2].
        shear_F_knots: (L,) calibration shear loads, increasing, -1..1 N [N].
        shear_centroid_knots: (2, N, L) mean centroid x_G (row 0, under shear
            along x_E) and y_G (row 1, shear along y_E) at those loads [mm].
        seed: seed of the calibration run.
    """

    optics: OpticsParams
    layout: DomeLayout
    normal_F_knots: np.ndarray
    normal_G_knots: np.ndarray
    shear_F_knots: np.ndarray
    shear_centroid_knots: np.ndarray
    seed: int

    def __post_init__(self):
        n = self.layout.n_elements
        shapes = {"normal_G_knots": (n, self.normal_F_knots.size),
                  "shear_centroid_knots": (2, n, self.shear_F_knots.size)}
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise ValueError(f"Calibration.{name} has shape "
                                 f"{getattr(self, name).shape}, expected {shape}")
        for name in ("normal_G_knots", "shear_centroid_knots"):
            if not np.all(np.diff(getattr(self, name), axis=-1) > 0.0):
                raise ValueError(f"Calibration.{name} is not strictly increasing "
                                 "for every element (a material function must be monotone)")
        object.__setattr__(self, "_g", RowCurves(self.normal_G_knots, self.normal_F_knots))
        # One curve set for both axes: rows 0..N-1 are x_G, N..2N-1 y_G.
        object.__setattr__(self, "_f", RowCurves(
            self.shear_centroid_knots.reshape(2 * n, -1), self.shear_F_knots))

    def normal_force(self, G):
        """F_z = g(G) per element [N] for G (N,); 0 where G == 0 (no spot). The
        reference form of the normal force `forces` computes in a kernel."""
        G = np.asarray(G, dtype=float)
        force = self._g(G)
        force[G <= 0.0] = 0.0
        return force

    def shear_force(self, centroid_mm):
        """(F_x, F_y) = (f(x_G), f(y_G)) per element [N] for centroid_mm (N, 2) from
        process_image; 0 where the centroid is NaN (no spot). The reference form of
        the shear `forces` computes in a kernel."""
        force = self._f(np.asarray(centroid_mm, dtype=float).T.ravel())
        force[np.isnan(force)] = 0.0
        return force.reshape(2, -1).T

    def curves(self):
        """(g, f): the RowCurves of F_z = g(G) (N rows) and of (F_x, F_y) = f(x_G, y_G)
        (2N rows: the x_G curves, then the y_G ones), as kernels.windows.calibrated_forces
        takes them."""
        return self._g, self._f

    def forces(self, G, centroid_mm):
        """(N, 3) (F_x, F_y, F_z) per element [N] from G (N,) and centroid_mm (N, 2):
        shear_force and normal_force for the elements with a spot (G > 0), in
        kernels.windows.calibrated_forces; the others read 0."""
        g, f = self.curves()
        return calibrated_forces(
            np.asarray(G, dtype=float), np.asarray(centroid_mm, dtype=float), g.shifted,
            g.slope, g.intercept, g.offset, g.first, g.last, f.shifted, f.slope,
            f.intercept, f.offset, f.first, f.last)

    def check_compatible(self, layout: DomeLayout, optics: OpticsParams, source="") -> None:
        """ValueError naming the first differing parameter (the layout's first: a
        dome radius changes the optics too), if any."""
        where = f"calibration file {source}" if source else "calibration"
        for kind, mine, theirs in (("layout", self.layout, layout),
                                   ("optics", self.optics, optics)):
            if mine != theirs:
                a, b = _as_dict(mine), _as_dict(theirs)
                field = next(k for k in a if a[k] != b[k])
                raise ValueError(
                    f"{where} was made for different {kind} parameters: {field} is "
                    f"{a[field]!r} there but {b[field]!r} here (a "
                    f"{self.layout.radius_m * 1e3:g} mm dome there, "
                    f"{layout.radius_m * 1e3:g} mm here); make a calibration for these "
                    "parameters (tactile-drake calibrate, or SensorConfig.calibrate) and "
                    "name it in sensor.calibration_file")

    def to_dict(self) -> dict:
        return {"format": FORMAT, "version": VERSION, "seed": self.seed,
                "optics": self.optics.to_dict(), "layout": _as_dict(self.layout),
                "normal": {"F_knots_N": self.normal_F_knots.tolist(),
                           "G_knots": self.normal_G_knots.tolist()},
                "shear": {"F_knots_N": self.shear_F_knots.tolist(),
                          "centroid_knots_mm": self.shear_centroid_knots.tolist(),
                          "normal_load_N": SHEAR_CALIBRATION_NORMAL_N}}

    def save(self, path) -> pathlib.Path:
        path = pathlib.Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_dict(), indent=1) + "\n")
        return path

    @classmethod
    def load(cls, path=DEFAULT_PATH, layout: DomeLayout | None = None,
             optics: OpticsParams | None = None) -> "Calibration":
        """Read a calibration file; if layout/optics are given, check they match.

        Raises FileNotFoundError (missing file) or ValueError (corrupt file, wrong
        format/version, or made for other parameters), naming the file.
        """
        path = pathlib.Path(path)
        if path.is_dir():
            raise ValueError(f"calibration file {path} is a directory, not a calibration "
                             "file")
        if not path.is_file():
            raise FileNotFoundError(
                f"calibration file {path} not found; create it with "
                "`tactile-drake calibrate` (tactile_drake.sensor.calibration."
                "write_default_calibration)")
        try:
            data = json.loads(path.read_text())
            if data.get("format") != FORMAT or data.get("version") != VERSION:
                raise ValueError(f"format/version is {data.get('format')!r}/"
                                 f"{data.get('version')!r}, expected {FORMAT!r}/{VERSION}")
            calibration = cls(
                optics=OpticsParams.from_dict(data["optics"]),
                layout=DomeLayout(**data["layout"]),
                normal_F_knots=np.array(data["normal"]["F_knots_N"], dtype=float),
                normal_G_knots=np.array(data["normal"]["G_knots"], dtype=float),
                shear_F_knots=np.array(data["shear"]["F_knots_N"], dtype=float),
                shear_centroid_knots=np.array(data["shear"]["centroid_knots_mm"],
                                              dtype=float),
                seed=int(data["seed"]))
        except (ValueError, KeyError, TypeError, AttributeError) as error:
            raise ValueError(f"calibration file {path} is corrupt or invalid: "
                             f"{type(error).__name__}: {error}") from error
        if layout is not None or optics is not None:
            calibration.check_compatible(layout or calibration.layout,
                                         optics or calibration.optics, source=str(path))
        return calibration


def _as_dict(params) -> dict:
    if isinstance(params, DomeLayout):
        return {name: getattr(params, name) for name in LAYOUT_FIELDS}
    return params.to_dict()


def _mean_response(layout, optics, loads_E, rng, n_frames):
    """Mean G (N,) and centroid (N, 2) over n_frames images of the same loads."""
    results = [process_image(render_image(layout, optics, loads_E, rng), layout, optics)
               for _ in range(n_frames)]
    return (np.mean([r["G"] for r in results], axis=0),
            np.mean([r["centroid_mm"] for r in results], axis=0))


def run_calibration(optics: OpticsParams | None = None, seed: int = 0,
                    layout: DomeLayout | None = None, n_frames: int = 8,
                    n_normal: int = 60, n_shear: int = 20) -> Calibration:
    """Press every element with known loads and fit g and f (see module docstring).

    Args:
        optics, layout: parameters to calibrate for (defaults if None).
        seed: seed of the read noise during calibration.
        n_frames: images averaged per calibration load.
        n_normal: normal calibration loads (besides the zero load).
        n_shear: shear calibration loads per sign and axis (besides zero).
    """
    optics = optics or OpticsParams()
    layout = layout or DomeLayout()
    rng = np.random.default_rng(seed)
    n = layout.n_elements
    normal_F = np.concatenate([[0.0], np.geomspace(*CALIBRATED_NORMAL_N, n_normal)])
    normal_G = np.zeros((n, normal_F.size))
    for j, load in enumerate(normal_F[1:], start=1):
        loads_E = np.zeros((n, 3))
        loads_E[:, 2] = load
        normal_G[:, j] = _mean_response(layout, optics, loads_E, rng, n_frames)[0]

    shear_F = np.linspace(-CALIBRATED_SHEAR_N, CALIBRATED_SHEAR_N, 2 * n_shear + 1)
    shear_centroid = np.zeros((2, n, shear_F.size))
    loads_E = np.zeros((n, 3))
    loads_E[:, 2] = SHEAR_CALIBRATION_NORMAL_N
    for axis in (0, 1):
        for j, load in enumerate(shear_F):
            loads_E[:, :2] = 0.0
            loads_E[:, axis] = load
            shear_centroid[axis, :, j] = _mean_response(layout, optics, loads_E, rng,
                                                        n_frames)[1][:, axis]
    return Calibration(optics=optics, layout=layout, normal_F_knots=normal_F,
                       normal_G_knots=normal_G, shear_F_knots=shear_F,
                       shear_centroid_knots=shear_centroid, seed=seed)


def write_default_calibration(path=None, seed: int = 0) -> pathlib.Path:
    """Calibrate the default layout and optics and save it (default: the packaged
    tactile_drake/data/calibration.json). Returns the path written."""
    return run_calibration(seed=seed).save(DEFAULT_PATH if path is None else path)


def load_default_calibration(layout: DomeLayout | None = None,
                             optics: OpticsParams | None = None) -> Calibration:
    """The packaged calibration, checked against layout/optics (defaults if None)."""
    return Calibration.load(DEFAULT_PATH, layout or DomeLayout(), optics or OpticsParams())
