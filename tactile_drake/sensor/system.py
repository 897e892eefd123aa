"""OpticalTactileSensor: the LeafSystem around the sensor's pure signal chain, and
`OpticalTactileSensor.AddToBuilder`, which puts one on a body's compliant dome.

Every `period` (100 ms) it reads the plant's contact results and its fingertip's pose (from
the plant's geometry poses, a FramePoseVector read by reference: the body-pose list is
converted to Python objects on every read), and runs
    hydroelastic pressure on the dome (contact_sampling)
    → true element loads (element_loads)
    → CCD image → grey-scale G, centroids, per-sample displacements → calibrated
      forces (measurement.measure)
and keeps the results in its state; every output but the image is a state output and
the image is computed from that state when asked for, so nothing here runs at the
plant's step rate.
"""

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.geometry import FramePoseVector
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.sensors import ImageGrey8U

from tactile_drake.errors import SensorSetupError
from tactile_drake.sensor import mounting
from tactile_drake.sensor.config import SensorConfig
from tactile_drake.sensor.contact_filter import dome_contacts
from tactile_drake.sensor.contact_sampling import sample_contacts
from tactile_drake.sensor.dome import wrench_S
from tactile_drake.sensor.element_loads import element_loads
from tactile_drake.sensor.measurement import Measurement
from tactile_drake.sensor.optics import render_image

# Noise seeds live in a float parameter: integers up to 2^53 are exact there.
_MAX_SEED = 2 ** 53


class OpticalTactileSensor(LeafSystem):
    """The optical three-axis tactile sensor of seed 000 §II on a compliant hydroelastic
    dome: per element, the force measured through a rendered CCD image (eqs. 2, 5-9),
    beside the ground truth it was made from.

    .. pydrake_system::

        name: OpticalTactileSensor
        input_ports:
        - contact_results
        - geometry_poses
        output_ports:
        - measured_forces
        - force_S
        - moment_S
        - centroids
        - displacements
        - G
        - true_loads
        - true_wrench
        - sample_index
        - image

    One line per port: name: size; units; frame; rate (then what it holds). N is the
    layout's element count; E_i is element i's frame (seed 000 eq. 3: x_E meridional,
    y_E azimuthal, z_E the outward normal); S the sensor frame (origin So at the dome's
    centre, z_S its pole). Every output but the image is discrete state written by the
    sample at t = k period (k = 0, 1, ...), held until the next.

    - contact_results: abstract ContactResults; N, Pa; W; read every period.
        The plant's contact results; of them, the dome's hydroelastic contacts.
    - geometry_poses: abstract FramePoseVector; m; W; read every period.
        The plant's geometry poses, for the body's pose: X_WS = X_WB X_BS.
    - measured_forces: 3N; N; E_i; every period.
        (F_x, F_y, F_z) per element, row-major, F_z > 0 pressing (eq. 2).
    - force_S: 3; N; S; every period.
        The measured element forces resolved in S and summed: the force on the dome.
    - moment_S: 3; N m; S; every period.
        Their moment about So, each element's force applied at its centre.
    - centroids: 2N; m; E_i; every period.
        (x_G, y_G) from each element's rest position (eqs. 6-7); NaN without a spot.
    - displacements: 2N; m; E_i; every period.
        (dx_G, dy_G) since the previous sample (eqs. 8-9).
    - G: N; grey level mm^2; none; every period.
        The integrated grey-scale value of each element (eq. 5).
    - true_loads: 3N; N; E_i; every period.
        Ground truth (shear_x, shear_y, normal) per element, normal > 0 pressing.
    - true_wrench: 6; N, N m; S; every period.
        The plant's force on the dome and its moment about So (ground truth).
    - sample_index: 1; none; none; every period.
        The number of samples taken (a change marks a new sample).
    - image: abstract ImageGrey8U (H x W); grey level; x_S columns, y_S rows; when asked.
        The last sample's CCD image (the background before the first), rendered again
        from the state.

    The read noise of sample k is drawn from numpy.random.default_rng((seed, k)), seed
    the context's `noise_seed` numeric parameter (set_noise_seed): two contexts of one
    diagram draw their own noise, each deterministic.
    """

    def __init__(self, body_frame_id, X_BS, dome_geometry_id, layout, optics, calibration,
                 period=0.1, seed=0, samples_per_edge=2):
        """Most users call AddToBuilder, which finds and checks these; this constructor
        checks only the calibration against the layout and optics.

        Args:
            body_frame_id: the geometry FrameId of the dome's body B
                (plant.GetBodyFrameIdOrThrow(body.index())).
            X_BS: RigidTransform, the sensor frame S in B: origin at the dome's centre,
                z_S along its pole.
            dome_geometry_id: the GeometryId of the dome's compliant hydroelastic
                geometry; only contacts of this geometry are read.
            layout: DomeLayout, the dome's radius and sensing elements.
            optics: OpticsParams, the camera, spot and feeler laws.
            calibration: Calibration made for this layout and optics (ValueError
                otherwise, naming the first parameter that differs).
            period: sampling interval (s, > 0).
            seed: the default noise seed (a non-negative integer), the value of the
                `noise_seed` parameter in a new context.
            samples_per_edge: each contact-surface triangle is sampled on an n×n
                barycentric grid (n² samples) to resolve pressure over the elements.
        """
        super().__init__()
        if not period > 0:
            raise ValueError(f"OpticalTactileSensor: period must be > 0 s, got {period}")
        self._measure = Measurement(layout, optics, calibration)  # checks compatibility
        self._body_frame_id = body_frame_id
        self._X_BS = X_BS
        self._dome_id = dome_geometry_id
        self._layout, self._optics = layout, optics
        self._period = period
        self._default_seed = _checked_seed(seed)
        self._samples_per_edge = samples_per_edge
        n = layout.n_elements
        self.num_elements = n
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", Value(ContactResults()))
        self._poses_port = self.DeclareAbstractInputPort(
            "geometry_poses", Value(FramePoseVector()))
        self._seed_index = self.DeclareNumericParameter(
            BasicVector([float(self._default_seed)]))
        self._sizes = {"measured_forces": 3 * n, "force_S": 3, "moment_S": 3,
                       "centroids": 2 * n, "displacements": 2 * n, "G": n,
                       "true_loads": 3 * n, "true_wrench": 6, "sample_index": 1}
        self._index = {name: self.DeclareDiscreteState(size)
                       for name, size in self._sizes.items()}
        for name, index in self._index.items():
            self.DeclareStateOutputPort(name, index)
        self.DeclareAbstractOutputPort(
            "image", lambda: AbstractValue.Make(self._image_value(self._background())),
            self._calc_image, prerequisites_of_calc={self.xd_ticket(), self.pn_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=period, offset_sec=0.0,
                                                    update=self._update)
        # Most samples see no contact on the dome; when the read noise alone stays dark
        # such a sample is the same every time: taken once here, written again when it
        # recurs.
        self._no_contact_values = None
        if self._measure.windows_only:
            values = self._state_values(*self._sample([], RigidTransform(), None, 0,
                                                      self._default_seed), 0)
            del values["sample_index"]
            self._no_contact_values = values

    @staticmethod
    def AddToBuilder(builder, plant, scene_graph, body, config=None, *, X_BS=None,
                     dome_geometry_id=None, calibration=None, seed=0, name=None,
                     meshcat=None):
        """Add a sensor on `body`'s dome to `builder`, connect its inputs to `plant`,
        and return it (the shape of Drake's *.AddToBuilder).

        The dome and S are checked first, each problem a SensorSetupError of one
        sentence (tactile_drake/sensor/mounting.py): the geometry is on `body`,
        compliant hydroelastic, a sphere or hemisphere of config.dome_radius_m; S at
        its centre with z_S along config.pole_direction_G; the plant's contact model
        and every geometry that can touch the dome hydroelastic.

        Args:
            builder: the DiagramBuilder holding `plant` and `scene_graph`.
            plant: the finalized MultibodyPlant (registered with `scene_graph`).
            scene_graph: its SceneGraph (the dome's shape and properties are read from
                its model inspector).
            body: the RigidBody that carries the dome.
            config: SensorConfig (its defaults: the papers' 10 mm, 41-element sensor).
            X_BS: the sensor frame S in the body frame B; default: at the dome's centre
                with z_S along the pole (pole_direction_G in the dome geometry's frame).
            dome_geometry_id: the dome's GeometryId; default: the body's only collision
                geometry, else the one named 'dome', else its only sphere.
            calibration: a Calibration; default: config's calibration_file (or the
                packaged one), which must match the layout and optics.
            seed: the default noise seed (the `noise_seed` parameter of new contexts).
            name: the system's name; default '<body name>_tactile_sensor'.
            meshcat: if given, a TaxelVisualizer shows each element's measured force
                there (live, and in a Meshcat recording).
        """
        config = SensorConfig() if config is None else config
        body_name = body.name()
        name = name or f"{body_name}_tactile_sensor"
        if not plant.is_finalized():
            raise SensorSetupError(f"sensor '{name}': the plant must be finalized before "
                                   "a sensor is added (call plant.Finalize() first)")
        try:
            config.validate(check_calibration=False)
        except ValueError as error:
            raise SensorSetupError(f"sensor '{name}': SensorConfig: {error}") from None
        inspector = scene_graph.model_inspector()
        pole_G = config.pole_G()
        if dome_geometry_id is None:
            dome_geometry_id = mounting.find_dome_geometry(plant, inspector, body)
        X_BG = mounting.check_dome(plant, inspector, body, dome_geometry_id,
                                   config.dome_radius_m, pole_G)
        X_BS = mounting.default_X_BS(X_BG, pole_G) if X_BS is None else X_BS
        mounting.check_sensor_frame(X_BS, X_BG, pole_G, config.dome_radius_m, body_name)
        mounting.check_contact_model(plant, inspector, dome_geometry_id, body_name)
        layout, optics = config.make_layout(), config.make_optics()
        try:
            if calibration is None:
                calibration = config.load_calibration(layout, optics)
            sensor = OpticalTactileSensor(
                plant.GetBodyFrameIdOrThrow(body.index()), X_BS, dome_geometry_id, layout,
                optics, calibration, period=config.period, seed=seed,
                samples_per_edge=config.contact_samples_per_edge)
        except (ValueError, FileNotFoundError) as error:
            raise SensorSetupError(f"sensor '{name}' on body '{body_name}': {error}") \
                from None
        builder.AddNamedSystem(name, sensor)
        builder.Connect(plant.get_contact_results_output_port(),
                        sensor.get_contact_results_input_port())
        builder.Connect(plant.get_geometry_pose_output_port(),
                        sensor.get_geometry_poses_input_port())
        if meshcat is not None:
            from tactile_drake.sensor.taxels import TaxelVisualizer
            TaxelVisualizer.AddToBuilder(builder, sensor, plant, meshcat)
        return sensor

    def get_contact_results_input_port(self):
        return self._contact_port

    def get_geometry_poses_input_port(self):
        return self._poses_port

    @property
    def layout(self):
        return self._layout

    @property
    def body_frame_id(self):
        return self._body_frame_id

    @property
    def X_BS(self):
        return self._X_BS

    @property
    def dome_geometry_id(self):
        return self._dome_id

    @property
    def period(self):
        return self._period

    def get_noise_seed(self, context):
        """The noise seed of this sensor's `context`."""
        value = context.get_numeric_parameter(self._seed_index).GetAtIndex(0)
        return _checked_seed(int(value) if value == int(value) else value)

    def set_noise_seed(self, context, seed):
        """Draw this context's read noise from `seed` (a non-negative integer)."""
        context.get_mutable_numeric_parameter(self._seed_index).SetAtIndex(
            0, float(_checked_seed(seed)))

    def _background(self):
        size = self._optics.image_size_px
        return np.full((size, size), self._optics.background_level, dtype=np.uint8)

    @staticmethod
    def _image_value(pixels):
        image = ImageGrey8U(pixels.shape[1], pixels.shape[0])
        image.mutable_data[:, :, 0] = pixels
        return image

    def sample(self, contact_results, X_WS, previous_centroids_mm, sample_index,
               noise_seed=None):
        """One sample as pure data (also used by the tests and the benchmark);
        noise_seed: default, the constructor's seed."""
        seed = self._default_seed if noise_seed is None else noise_seed
        return self._sample(dome_contacts(contact_results, self._dome_id), X_WS,
                            previous_centroids_mm, sample_index, seed)

    def _sample(self, contacts, X_WS, previous_centroids_mm, sample_index, noise_seed):
        s = sample_contacts(contacts, X_WS, self._samples_per_edge)
        truth = element_loads(self._layout, s.p_SQ, s.pressure, s.area, s.n_S, s.f_S,
                              s.m_S_So)
        measured = self._measure(truth["loads_E"], previous_centroids_mm,
                                 (noise_seed, sample_index))
        return s, truth, measured

    def image(self, true_loads_E, sample_index, noise_seed):
        """The CCD image (H, W) uint8 of sample `sample_index` (0, 1, ...) with these
        true loads."""
        return render_image(self._layout, self._optics, true_loads_E,
                            np.random.default_rng((noise_seed, sample_index)))

    def _calc_image(self, context, output):
        discrete = context.get_discrete_state()
        taken = int(discrete.get_vector(self._index["sample_index"]).GetAtIndex(0))
        if taken == 0:
            pixels = self._background()
        else:
            loads = discrete.get_vector(self._index["true_loads"]).CopyToVector()
            pixels = self.image(loads.reshape(-1, 3), taken - 1,
                                self.get_noise_seed(context))
        output.get_mutable_value().mutable_data[:, :, 0] = pixels

    def _state_values(self, s, truth, measured, index):
        """The state vectors of sample `index`, by state name."""
        force_S, moment_S = wrench_S(self._layout, measured["forces_E"])
        return {"measured_forces": measured["forces_E"].reshape(-1),
                "force_S": force_S, "moment_S": moment_S,
                "centroids": measured["centroid_mm"].reshape(-1) * 1e-3,
                "displacements": measured["displacement_mm"].reshape(-1) * 1e-3,
                "G": measured["G"], "true_loads": truth["loads_E"].reshape(-1),
                "true_wrench": np.concatenate([s.f_S, s.m_S_So]),
                "sample_index": np.array([index + 1.0])}

    def _update(self, context, state):
        contacts = dome_contacts(self._contact_port.Eval(context), self._dome_id)
        discrete = state.get_mutable_discrete_state()
        index = int(discrete.value(self._index["sample_index"])[0])
        if not contacts and self._no_contact_values is not None:
            values = dict(self._no_contact_values, sample_index=np.array([index + 1.0]))
        else:
            X_WS = self._poses_port.Eval(context).value(self._body_frame_id) @ self._X_BS
            previous = None
            if index > 0:
                previous = discrete.value(self._index["centroids"]).reshape(-1, 2) * 1e3
            values = self._state_values(
                *self._sample(contacts, X_WS, previous, index, self.get_noise_seed(context)),
                index)
        for name, state_index in self._index.items():
            discrete.set_value(state_index, values[name])


def _checked_seed(seed):
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) \
            or not 0 <= seed < _MAX_SEED:
        raise ValueError(f"noise seed must be an integer within [0, 2^53), got {seed!r}")
    return int(seed)


def add_sensor(builder, station, sensor_name, config, seed=0, meshcat=None):
    """OpticalTactileSensor.AddToBuilder for the station's dome at `sensor_name` (its S
    frame), named `sensor_name`."""
    frame = station.sensor_frames[sensor_name]
    return OpticalTactileSensor.AddToBuilder(
        builder, station.plant, station.scene_graph, frame.body(), config,
        X_BS=frame.GetFixedPoseInBodyFrame(),
        dome_geometry_id=station.dome_geometry_ids[sensor_name], seed=seed,
        name=sensor_name, meshcat=meshcat)
