"""TaxelVisualizer: each sensing element's measured force drawn on its dome in Meshcat,
live and in a Meshcat recording (the HTML replay)."""

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import Cylinder, FramePoseVector, Rgba
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

from tactile_drake.sensor.dome import element_forces_S

_ELEMENT_COLOUR = Rgba(0.35, 0.35, 0.4, 1.0)
_FORCE_COLOUR = Rgba(0.9, 0.15, 0.1, 1.0)
_DISC_THICKNESS = 0.02  # of the dome radius, like the arrows' shaft radius
_SHAFT_RADIUS = 0.02


class TaxelVisualizer(LeafSystem):
    """Draws a sensor's elements (grey discs on the dome) and each element's measured
    force on the dome (a red arrow ending at the element, length_per_newton_m metres per
    newton) in Meshcat, under `path`.

    .. pydrake_system::

        name: TaxelVisualizer
        input_ports:
        - measured_forces
        - geometry_poses

    - measured_forces: 3N; N; E_i; read every period.
        The sensor's measured_forces.
    - geometry_poses: abstract FramePoseVector; m; W; read every period.
        The plant's geometry poses, for X_WS.

    It publishes half a period after each sample, so every frame shows the newest one;
    while Meshcat records (MeshcatVisualizer.StartRecording), each frame is recorded
    too (the arrows' pose, length and visibility), so the replay shows them.
    """

    def __init__(self, meshcat, layout, body_frame_id, X_BS, period, path,
                 length_per_newton_m=0.01):
        """Args:
            meshcat: the Meshcat to draw in.
            layout: the sensor's DomeLayout.
            body_frame_id, X_BS: the geometry FrameId of the dome's body B and the
                sensor frame S in B (as the sensor has them).
            period: the sensor's sampling period (s).
            path: the Meshcat path to draw under.
            length_per_newton_m: arrow length per newton of element force (m/N).
        """
        super().__init__()
        self._meshcat, self._layout = meshcat, layout
        self._body_frame_id, self._X_BS = body_frame_id, X_BS
        self._path, self._length_per_newton = path, length_per_newton_m
        self._forces_port = self.DeclareVectorInputPort("measured_forces",
                                                        3 * layout.n_elements)
        self._poses_port = self.DeclareAbstractInputPort("geometry_poses",
                                                         Value(FramePoseVector()))
        self.DeclareInitializationPublishEvent(self._draw_elements)
        self.DeclarePeriodicPublishEvent(period, 0.5 * period, self._draw_forces)

    @staticmethod
    def AddToBuilder(builder, sensor, plant, meshcat, path=None, length_per_newton_m=0.01):
        """Add a TaxelVisualizer of `sensor` (an OpticalTactileSensor in `builder`) and
        connect it to the sensor and `plant`; path defaults to
        '/drake/tactile/<sensor name>'."""
        visualizer = builder.AddNamedSystem(
            f"{sensor.get_name()}_taxels",
            TaxelVisualizer(meshcat, sensor.layout, sensor.body_frame_id, sensor.X_BS,
                            sensor.period, path or f"/drake/tactile/{sensor.get_name()}",
                            length_per_newton_m))
        builder.Connect(sensor.GetOutputPort("measured_forces"),
                        visualizer.get_input_port(0))
        builder.Connect(plant.get_geometry_pose_output_port(),
                        visualizer.get_input_port(1))
        return visualizer

    def _draw_elements(self, context):
        radius = self._layout.radius_m
        self._meshcat.Delete(self._path)
        disc = Cylinder(0.5 * self._layout.footprint_diameter_m, _DISC_THICKNESS * radius)
        shaft = Cylinder(_SHAFT_RADIUS * radius, 1.0)
        for i in range(self._layout.n_elements):
            element = f"{self._path}/element_{i}"
            self._meshcat.SetObject(element, disc, _ELEMENT_COLOUR)
            self._meshcat.SetTransform(element, RigidTransform(
                RotationMatrix(self._layout.R_S_E[i]), self._layout.p_SE[i]))
            force = f"{self._path}/force_{i}"
            # A unit shaft along -z of its node, which is scaled to the arrow's length.
            self._meshcat.SetObject(f"{force}/shaft", shaft, _FORCE_COLOUR)
            self._meshcat.SetTransform(f"{force}/shaft", RigidTransform([0.0, 0.0, -0.5]))
            self._meshcat.SetProperty(force, "visible", False)
        self._draw_forces(context)

    def _draw_forces(self, context):
        t = context.get_time()
        X_WS = self._poses_port.Eval(context).value(self._body_frame_id) @ self._X_BS
        self._meshcat.SetTransform(self._path, X_WS, t)
        f_S_elements = element_forces_S(self._layout, self._forces_port.Eval(context))
        for i, f_S in enumerate(f_S_elements):
            length = np.linalg.norm(f_S) * self._length_per_newton
            path = f"{self._path}/force_{i}"
            self._meshcat.SetProperty(path, "visible", bool(length > 0), t)
            if length > 0:
                self._meshcat.SetTransform(path, RigidTransform(
                    RotationMatrix.MakeFromOneVector(f_S, 2), self._layout.p_SE[i]), t)
                self._meshcat.SetProperty(path, "scale", [1.0, 1.0, length], t)
