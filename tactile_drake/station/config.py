"""What the station is built from: Drake's plant config and model directives, the scene in
front of the arm, the fingertip domes' contact properties and the Meshcat options — the
scope of RussTedrake/manipulation's `Scenario` for `MakeHardwareStation`. No controller,
sensor or experiment setting is here; the composite scenario above
(`tactile_drake.experiments.scenario`) carries these fields at the same YAML paths."""

import dataclasses as dc

from pydrake.multibody.parsing import AddDirectives, ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig

from tactile_drake.errors import require
from tactile_drake.ranges import Choice, ListOf, Range, Text, check_paths
from tactile_drake.station.objects import object_spec

ARM_SCENE = "package://tactile_drake/scenes/arm_on_floor.dmd.yaml"
PRESS_RIG_SCENE = "package://tactile_drake/scenes/press_rig.dmd.yaml"


@dc.dataclass
class FingertipConfig:
    """Contact properties of the compliant-hydroelastic fingertip domes (silicone rubber
    feelers over an acrylic dome). They replace the defaults written in the SDF."""
    hydroelastic_modulus: float = 1.0e6  # Pa
    hunt_crossley_dissipation: float = 5.0  # s/m
    friction: float = 0.8  # static = dynamic Coulomb coefficient
    resolution_hint: float = 0.005  # m, the dome's tetrahedral mesh


@dc.dataclass
class SceneConfig:
    """What stands in front of the arm (or under the press rig). Positions are in the arm
    frame AG, in millimetres; no controller reads any of these."""
    # A catalogue name, box or cylinder (built from the object_* fields below), a path
    # to an .sdf or .urdf file (one free body, hydroelastic collision geometry), a
    # package:// URL, or '' for none (station/objects.py).
    object: str = "paper_box"
    # (y_AG, z_AG) of the object's centre; it rests on the floor.
    object_position_mm: list[float] = dc.field(default_factory=lambda: [250.0, -200.0])
    object_yaw_deg: float = 0.0
    # The object's mass (and rotational inertia) times this: a lighter or heavier object
    # of the same shape and material; free objects only.
    object_mass_scale: float = 1.0
    # The parametric box's (width x width x height) or upright cylinder's (diameter
    # width): its size, mass and material; not read for other objects. The default
    # is the wood block's.
    object_width_mm: float = 40.0  # across the fingers' closing direction at yaw 0
    object_height_mm: float = 40.0
    object_mass_kg: float = 0.038
    object_hydroelastic_modulus: float = 1.0e7  # Pa
    object_friction: float = 0.6  # static = dynamic Coulomb coefficient
    object_hunt_crossley_dissipation: float = 20.0  # s/m
    # The stiffness class that counts as correct: 'soft', 'medium' or 'hard'; '' takes
    # the catalogue's, or for any other object the one its pressure gradient calls for
    # (objects.derived_stiffness).
    object_stiffness: str = ""
    # Top of the place table above the floor; 0 means no table (release on the floor).
    place_surface_height_mm: float = 20.0
    # (y_AG, z_AG) of the place table's centre.
    place_table_position_mm: list[float] = dc.field(default_factory=lambda: [250.0, -100.0])
    # Drake's hydroelastic margin (speculative contact constraints) on a free object: at
    # 20-25 ms plant steps a block lying on the floor chatters and walks without it (the
    # first step drops it g h^2 = 3.9-6.1 mm into the floor; Drake's flat-on-flat
    # instability, drake#21514); with it, it settles after drops of up to 10 mm. It adds
    # no force at a distance; the sensor ignores the skirt's negative pressures. 0: none.
    object_hydroelastic_margin_mm: float = 1.0
    # Press rig only: tilt of the pressed surface about the rig's y axis.
    press_tilt_deg: float = 0.0


@dc.dataclass
class MeshcatConfig:
    """Visualisation (off unless the CLI asks for it)."""
    show_contact_forces: bool = False


def scene_directives(url):
    """The model directives of one packaged scene file."""
    return [ModelDirective(add_directives=AddDirectives(file=url))]


def default_plant_config():
    # 25 ms, one step per 40 Hz controller tick: the plant alone replaying a transfer's
    # arm motion runs 1.9-2.3x faster than at 10 ms (scripts/benchmark.py transfer). It
    # needs Drake's hydroelastic margin on the free objects (models/objects/*.sdf:
    # at 20-25 ms a block lying on the floor chatters and walks without it, Drake's
    # flat-on-flat instability). The weight change runs its own smaller step (creep).
    # Stiction tolerance 10 um/s: the lagged model's friction is regularised with
    # max(v_s, a solver term), and a held object creeps at about that speed times
    # r / sqrt(1 - r^2) (r = load / friction limit); with Drake's 0.1 mm/s the held cup
    # of the weight change crept 0.10-0.16 mm/s, with 10 um/s 0.01-0.03 mm/s.
    return MultibodyPlantConfig(time_step=0.025,
                                contact_model="hydroelastic_with_fallback",
                                discrete_contact_approximation="lagged",
                                stiction_tolerance=1.0e-5)


# The valid range of each field of the station's configs, by its path in StationConfig
# (and the scenario): declared here, as Drake's MultibodyPlantConfig cannot carry them.
STATION_RANGES = {
    # Drake's MultibodyPlantConfig: a discrete plant (the sensor reads the hydroelastic
    # pressure fields of a discrete SAP solve); 50 ms is twice the controllers' period.
    "plant_config.time_step": Range(0, 0.05, "s", low_open=True),
    "plant_config.use_sampled_output_ports": Choice((True, False)),
    "plant_config.penetration_allowance": Range(1e-6, 0.1, "m"),
    # Below ~1e-8 m/s the regularised friction is too stiff for the solver.
    "plant_config.stiction_tolerance": Range(1e-8, 0.1, "m/s"),
    "plant_config.contact_model": Choice(("hydroelastic", "hydroelastic_with_fallback"),
                                         "the sensor reads hydroelastic pressure fields"),
    # SAP-based approximations that run this arm's implicit joint PD stably; 'tamsi'
    # fails to converge and 'sap' goes NaN here.
    "plant_config.discrete_contact_approximation": Choice(("lagged", "similar")),
    "plant_config.sap_near_rigid_threshold": Range(0, 10),
    "plant_config.contact_surface_representation": Choice(("polygon", "triangle")),
    "plant_config.adjacent_bodies_collision_filters": Choice((True, False)),
    # The scene: positions in the arm frame AG (mm), within the floor around the arm.
    # A name, a path or a URL, checked by reading the model (station/objects.py).
    "scene.object": Text(),
    "scene.object_position_mm": ListOf(Range(-1000, 1000, "mm"), 2, 2, "[y_AG, z_AG]"),
    "scene.object_yaw_deg": Range(-180, 180, "deg"),
    "scene.object_mass_scale": Range(0.1, 10),
    # The parametric object: from a thin card the fingers still span to a tall bottle;
    # from a feather to what no grip of F2 holds; moduli from foam to well past metal
    # (Drake's compliant-hydroelastic range; rigid is a model file's choice).
    "scene.object_width_mm": Range(5, 150, "mm"),
    "scene.object_height_mm": Range(5, 300, "mm"),
    "scene.object_mass_kg": Range(0, 5, "kg", low_open=True),
    "scene.object_hydroelastic_modulus": Range(1e3, 1e10, "Pa"),
    "scene.object_friction": Range(0, 3, low_open=True),
    "scene.object_hunt_crossley_dissipation": Range(0, 100, "s/m"),
    "scene.object_stiffness": Choice(("", "soft", "medium", "hard"), "'' for the model's"),
    "scene.object_hydroelastic_margin_mm": Range(0, 10, "mm"),
    "scene.place_surface_height_mm": Range(0, 100, "mm"),
    "scene.place_table_position_mm": ListOf(Range(-1000, 1000, "mm"), 2, 2,
                                            "[y_AG, z_AG]"),
    "scene.press_tilt_deg": Range(-60, 60, "deg"),
    "fingertip.hydroelastic_modulus": Range(1e3, 1e9, "Pa"),
    "fingertip.hunt_crossley_dissipation": Range(0, 100, "s/m"),
    "fingertip.friction": Range(0, 3, low_open=True),
    "fingertip.resolution_hint": Range(0.001, 0.05, "m"),
    "meshcat.show_contact_forces": Choice((True, False)),
}


@dc.dataclass
class StationConfig:
    """The station's whole input: `AddStation(builder, station_config)`."""
    plant_config: MultibodyPlantConfig = dc.field(default_factory=default_plant_config)
    directives: list[ModelDirective] = dc.field(
        default_factory=lambda: scene_directives(ARM_SCENE))
    scene: SceneConfig = dc.field(default_factory=SceneConfig)
    fingertip: FingertipConfig = dc.field(default_factory=FingertipConfig)
    meshcat: MeshcatConfig = dc.field(default_factory=MeshcatConfig)

    def validate(self):
        """Raise ScenarioError naming the first invalid field (the directives are
        checked by Drake when the station is built)."""
        check_paths(self, STATION_RANGES)
        scene = self.scene
        spec = object_spec(scene)  # reads and checks the model, naming the field
        require(scene.object_mass_scale == 1.0 or spec is None or not spec.welded,
                "scene.object_mass_scale",
                f"must be 1 for '{scene.object}', which is welded to the world")


def press_rig_config(object_name="wood_block", tilt_deg=0.0, time_step=0.005):
    """One dome on the force-driven press rig over `object_name` (sensor tests and the
    sensor benchmark)."""
    config = StationConfig(directives=scene_directives(PRESS_RIG_SCENE),
                           scene=SceneConfig(object=object_name, press_tilt_deg=tilt_deg))
    config.plant_config.time_step = time_step
    return config

