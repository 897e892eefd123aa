"""The truth probe's contact reduction on real contacts: the press rig's dome pushing
on its (welded) object, and the transfer's object standing on the floor; its normal
part on a made-up contact."""

import types

import numpy as np
from pydrake.systems.analysis import Simulator

from tactile_drake.station.contact_summary import dome_contact_summary
from tactile_drake.experiments import transfer
from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.arm.kinematics import joint_targets
from tactile_drake.station.builder import MakeStation
from tactile_drake.station.config import press_rig_config
from tactile_drake.station.truth_probe import contact_forces


def _contact_results(diagram, station, duration, fix):
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    fix(context)
    simulator.AdvanceTo(duration)
    plant_context = station.plant.GetMyContextFromRoot(context)
    return station.plant.get_contact_results_output_port().Eval(plant_context)


def _object_ids(station):
    return {g.get_value() for g in
            station.plant.GetCollisionGeometriesForBody(station.object_body)}


def test_the_dome_force_is_the_contact_summarys():
    diagram, station = MakeStation(press_rig_config("wood_block"))
    results = _contact_results(diagram, station, 0.8, lambda context: diagram.GetInputPort(
        "press_rig.actuation").FixValue(context, [0, 0, -1.0, 0]))
    dome = station.dome_geometry_ids["rig_sensor"]
    plant = station.plant
    p_W_S = station.sensor_frames["rig_sensor"].CalcPoseInWorld(
        plant.GetMyContextFromRoot(diagram.CreateDefaultContext())).translation()
    (f_dome, f_support), (fn_dome,) = contact_forces(
        results, [dome.get_value()], _object_ids(station), [p_W_S])
    np.testing.assert_array_equal(f_dome, dome_contact_summary(results, dome)[:3])
    assert f_dome[2] > 0.5
    np.testing.assert_array_equal(f_support, 0.0)  # welded: only the dome touches it
    # A straight press: the force is the normal part, up to the friction's few mN.
    np.testing.assert_allclose(fn_dome, f_dome, atol=0.01)


def _made_up_contact(id_M, id_N, centroid_W, F_W):
    surface = types.SimpleNamespace(id_M=lambda: types.SimpleNamespace(get_value=lambda: id_M),
                                    id_N=lambda: types.SimpleNamespace(get_value=lambda: id_N),
                                    centroid=lambda: np.asarray(centroid_W, float))
    F_Ac_W = types.SimpleNamespace(translational=lambda: np.asarray(F_W, float))
    return types.SimpleNamespace(contact_surface=lambda: surface, F_Ac_W=lambda: F_Ac_W)


def _made_up_results(*contacts):
    return types.SimpleNamespace(num_hydroelastic_contacts=lambda: len(contacts),
                                 hydroelastic_contact_info=lambda i: contacts[i],
                                 num_point_pair_contacts=lambda: 0)


def test_the_normal_part_is_along_the_line_to_the_dome_centre():
    # Dome 1 (id 1) touched 10 mm below its centre by the object (id 9), which pushes it
    # up 1.0 N and along x 0.3 N (friction); dome 2 (id 2) is geometry N of a contact
    # 45 deg off its pole, so the force on it is -F_Ac_W.
    results = _made_up_results(
        _made_up_contact(1, 9, [0.0, 0.0, 0.0], [0.3, 0.0, 1.0]),
        _made_up_contact(9, 2, [1.0 + 0.01, 0.0, -0.01], [0.5, 0.0, -0.5]))
    (f1, f2, f_support), (fn1, fn2) = contact_forces(
        results, [1, 2], {9}, [np.array([0.0, 0.0, 0.01]), np.array([1.0, 0.0, 0.0])])
    np.testing.assert_allclose(f1, [0.3, 0.0, 1.0])
    np.testing.assert_allclose(fn1, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(f2, [-0.5, 0.0, 0.5])
    np.testing.assert_allclose(fn2, [-0.5, 0.0, 0.5])  # all along the radius
    np.testing.assert_array_equal(f_support, 0.0)


def test_the_floor_holds_a_standing_object_up():
    scenario = load_scenario(defaults=transfer.default_scenario())
    diagram, station = MakeStation(scenario.station_config())
    q = joint_targets(np.array(scenario.arm_trajectory.p_AG_initial), 0.045, 0.045)
    results = _contact_results(diagram, station, 1.5, lambda context: diagram.GetInputPort(
        "arm.desired_state").FixValue(context, np.concatenate([q, 0 * q])))
    domes = [g.get_value() for g in station.dome_geometry_ids.values()]
    (*f_domes, f_support), fn_domes = contact_forces(results, domes, _object_ids(station),
                                                     [np.zeros(3)] * len(domes))
    np.testing.assert_array_equal(fn_domes, 0.0)
    np.testing.assert_array_equal(f_domes, 0.0)
    # Only the floor touches it; F_Ac_W acts on the body of geometry M.
    (info,) = [results.hydroelastic_contact_info(i)
               for i in range(results.num_hydroelastic_contacts())]
    on_M = info.contact_surface().id_M().get_value() in _object_ids(station)
    f = info.F_Ac_W().translational()
    np.testing.assert_array_equal(f_support, f if on_M else -f)
    assert f_support[2] > 0.0  # up, against gravity
