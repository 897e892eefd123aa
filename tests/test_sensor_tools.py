"""Smoke tests of the benchmark helper and the example figure (no timing asserts)."""


from benchmarking.sensor_bench import scaled_optics, time_measure
from tactile_drake.sensor.camera import camera_geometry
from tactile_drake.sensor.dome import dense_layout
from sensor_image import save_example_image


def test_time_measure_runs_for_dense_layouts():
    for n in (41, 164):
        assert time_measure(n, repeats=2) > 0.0


def test_scaled_optics_fit_the_656_element_layout():
    layout = dense_layout(656)
    assert camera_geometry(layout, scaled_optics(layout)).flat_index.shape[0] == 656


def test_example_image_is_written(tmp_path):
    path = save_example_image(tmp_path / "sensor.png")
    assert path.stat().st_size > 1000
