"""OpticalTactileSensor: the LeafSystem around the sensor's pure signal chain.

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

Output ports (N elements, element frames E of seed 000 eq. 3; SI units):
    measured_forces    (3N) N, row-major (F_x, F_y, F_z) per element, eq. (2)
    centroids          (2N) m, (x_G, y_G) from each element's rest position, eqs. (6-7);
                       NaN while the element shows no spot
    displacements      (2N) m, (dx_G, dy_G) per sample, eqs. (8-9)
    G                  (N)  integrated grey-scale value, grey level·mm², eq. (5)
    true_loads         (3N) N, ground truth (shear_x, shear_y, normal) per element
    true_wrench        (6)  the plant's force on the dome f_S (N) and moment about the
                       dome centre m_S_So (N·m), in S
    sample_index       (1)  number of samples taken (a change marks a new sample)
    image              abstract: the last sample's CCD image, (H, W) uint8; rendered
                       again from the state (true loads, sample index) only when
                       evaluated, since the sample itself needs only the loaded windows
"""

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.geometry import FramePoseVector
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem

from tactile_drake.sensor.contact_filter import dome_contacts
from tactile_drake.sensor.contact_sampling import sample_contacts
from tactile_drake.sensor.element_loads import element_loads
from tactile_drake.sensor.measurement import Measurement
from tactile_drake.sensor.optics import render_image


class OpticalTactileSensor(LeafSystem):

    def __init__(self, body_frame_id, X_BS, dome_geometry_id, layout, optics, calibration,
                 period=0.1, seed=0, samples_per_edge=2):
        """body_frame_id: the geometry FrameId of the fingertip body B (the plant's
        GetBodyFrameIdOrThrow), X_BS: the sensor frame S in B."""
        super().__init__()
        if not period > 0:
            raise ValueError(f"OpticalTactileSensor: period must be > 0 s, got {period}")
        self._measure = Measurement(layout, optics, calibration)  # checks compatibility
        self._body_frame_id = body_frame_id
        self._X_BS = X_BS
        self._dome_id = dome_geometry_id
        self._layout, self._optics = layout, optics
        self._seed = seed
        self._samples_per_edge = samples_per_edge
        n = layout.n_elements
        self.num_elements = n
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", Value(ContactResults()))
        self._poses_port = self.DeclareAbstractInputPort(
            "geometry_poses", Value(FramePoseVector()))
        self._sizes = {"measured_forces": 3 * n, "centroids": 2 * n, "displacements": 2 * n,
                       "G": n, "true_loads": 3 * n, "true_wrench": 6, "sample_index": 1}
        self._index = {name: self.DeclareDiscreteState(size)
                       for name, size in self._sizes.items()}
        for name, index in self._index.items():
            self.DeclareStateOutputPort(name, index)
        self.DeclareAbstractOutputPort(
            "image", lambda: AbstractValue.Make(self._background()), self._calc_image,
            prerequisites_of_calc={self.xd_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=period, offset_sec=0.0,
                                                    update=self._update)
        # Most samples see no contact on the dome; when the read noise alone stays dark
        # such a sample is the same every time: taken once here, written again when it
        # recurs.
        self._no_contact_values = None
        if self._measure.windows_only:
            values = self._state_values(*self._sample([], RigidTransform(), None, 0), 0)
            self._no_contact_values = values[:-1]

    def _background(self):
        size = self._optics.image_size_px
        return np.full((size, size), self._optics.background_level, dtype=np.uint8)

    def _noise_seed(self, sample_index):
        """The read noise of sample `sample_index` is default_rng(this)'s."""
        return (self._seed, sample_index)

    def sample(self, contact_results, X_WS, previous_centroids_mm, sample_index):
        """One sample as pure data (also used by the tests and the benchmark)."""
        return self._sample(dome_contacts(contact_results, self._dome_id), X_WS,
                            previous_centroids_mm, sample_index)

    def _sample(self, contacts, X_WS, previous_centroids_mm, sample_index):
        s = sample_contacts(contacts, X_WS, self._samples_per_edge)
        truth = element_loads(self._layout, s.p_SQ, s.pressure, s.area, s.n_S, s.f_S,
                              s.m_S_So)
        measured = self._measure(truth["loads_E"], previous_centroids_mm,
                                 self._noise_seed(sample_index))
        return s, truth, measured

    def image(self, true_loads_E, sample_index):
        """The CCD image of sample `sample_index` (0, 1, ...) with these true loads."""
        return render_image(self._layout, self._optics, true_loads_E,
                            np.random.default_rng(self._noise_seed(sample_index)))

    def _calc_image(self, context, output):
        discrete = context.get_discrete_state()
        taken = int(discrete.get_vector(self._index["sample_index"]).GetAtIndex(0))
        if taken == 0:
            output.set_value(self._background())
            return
        loads = discrete.get_vector(self._index["true_loads"]).CopyToVector()
        output.set_value(self.image(loads.reshape(-1, 3), taken - 1))

    @staticmethod
    def _state_values(s, truth, measured, index):
        """The state vectors of sample `index`, in the order of self._index."""
        return (measured["forces_E"].reshape(-1), measured["centroid_mm"].reshape(-1) * 1e-3,
                measured["displacement_mm"].reshape(-1) * 1e-3, measured["G"],
                truth["loads_E"].reshape(-1), np.concatenate([s.f_S, s.m_S_So]),
                np.array([index + 1.0]))

    def _update(self, context, state):
        contacts = dome_contacts(self._contact_port.Eval(context), self._dome_id)
        discrete = state.get_mutable_discrete_state()
        index = int(discrete.value(self._index["sample_index"])[0])
        if not contacts and self._no_contact_values is not None:
            values = self._no_contact_values + (np.array([index + 1.0]),)
        else:
            X_WS = self._poses_port.Eval(context).value(self._body_frame_id) @ self._X_BS
            previous = None
            if index > 0:
                previous = discrete.value(self._index["centroids"]).reshape(-1, 2) * 1e3
            values = self._state_values(*self._sample(contacts, X_WS, previous, index),
                                        index)
        for state_index, value in zip(self._index.values(), values):
            discrete.set_value(state_index, value)


def add_sensor(builder, station, sensor_name, config, seed=0):
    """Build one OpticalTactileSensor for the dome at `sensor_name` (its S frame), add
    it to `builder` named `sensor_name`, and connect it to the plant."""
    layout, optics = config.make_layout(), config.make_optics()
    calibration = config.load_calibration(layout, optics)
    frame = station.sensor_frames[sensor_name]
    plant = station.plant
    sensor = builder.AddNamedSystem(sensor_name, OpticalTactileSensor(
        plant.GetBodyFrameIdOrThrow(frame.body().index()), frame.GetFixedPoseInBodyFrame(),
        station.dome_geometry_ids[sensor_name], layout, optics, calibration,
        period=config.period, seed=seed, samples_per_edge=config.contact_samples_per_edge))
    builder.Connect(plant.get_contact_results_output_port(),
                    sensor.GetInputPort("contact_results"))
    builder.Connect(plant.get_geometry_pose_output_port(),
                    sensor.GetInputPort("geometry_poses"))
    return sensor
