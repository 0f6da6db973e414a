"""The Python module against a run of the mvfusion binary on a generated capture (pytest)."""
import json
import os
import subprocess

import numpy
import pytest

import mvfusion

BINARY = os.environ["MVFUSION_BINARY"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mvfusion")
    capture = folder / "capture"
    subprocess.run([BINARY, "synth", "--seed", "3", "--frames", "6", "--width", "320", "--height", "240",
                    "--primitives", "3", "--supersampling", "1", "-o", str(capture)], check=True, capture_output=True)
    model = mvfusion.run(str(capture), str(folder / "out"), levels=[1, 2], config={"shapes": {}, "levels": [1]})
    return folder, model


def test_run_returns_the_scene_model_it_wrote(run):
    folder, model = run
    written = json.load(open(folder / "out" / "scene_model.json"))
    assert model.levels == [1, 2]
    assert len(model.frames) == 6
    for frame, expected in zip(model.frames, written["frames"]):
        assert frame.world_from_camera.shape == (4, 4)
        numpy.testing.assert_allclose(frame.world_from_camera, numpy.array(expected["world_from_camera"]), atol=1e-12)
    assert len(model.primitives) == len(written["primitives"])
    for primitive in model.primitives:
        assert primitive.type in ("cuboid", "cylinder")
        assert primitive.world_from_shape.shape == (4, 4)
        assert primitive.size.shape == (3,)
    assert model.table_plane.shape == (4,)
    grasps = json.load(open(folder / "out" / "grasps.json"))
    assert [g.object for g in model.grasps] == [o["object"] for o in grasps["objects"]]
    for ours, theirs in zip(model.grasps, grasps["objects"]):
        assert ours.kind == "primitive"
        assert len(ours.grasps) == len(theirs["grasps"])
        for grasp, expected in zip(ours.grasps, theirs["grasps"]):
            numpy.testing.assert_allclose(grasp.world_from_gripper, numpy.array(expected["world_from_gripper"]), atol=1e-9)
            assert grasp.score == pytest.approx(expected["score"])


def test_load_reads_a_finished_run_and_its_cloud(run):
    folder, model = run
    loaded = mvfusion.load(str(folder / "out"))
    assert len(loaded.frames) == len(model.frames)
    points, colors = loaded.point_cloud()
    assert points.dtype == numpy.float32 and points.shape[1] == 3 and points.shape[0] > 1000
    assert colors.shape == points.shape
    assert "6 frames" in repr(loaded)


def test_bad_input_raises_with_the_file_named(tmp_path):
    with pytest.raises(RuntimeError, match="missing: capture folder not found"):
        mvfusion.run(str(tmp_path / "missing"), str(tmp_path / "out"))
    with pytest.raises(RuntimeError, match="unknown option 'levelz'"):
        mvfusion.run(str(tmp_path / "missing"), str(tmp_path / "out"), config={"levelz": [1]})
    # A backend's own keys, however deep, are named with their whole path.
    with pytest.raises(RuntimeError, match=r"unknown option 'objects\.detection\.dope\.wieghts'"):
        mvfusion.run(str(tmp_path / "missing"), str(tmp_path / "out"),
                     config={"objects": {"detection": {"dope": {"wieghts": {}}}}})
