import importlib.util

import mujoco
import pinocchio as pin

from hrc_gym.assets import asset_path, assets_dir
from hrc_gym.robot import CAPSULES, names


def test_assets_found_and_load_in_both_engines():
    robot = asset_path("ur5e.xml")
    scene = asset_path("scene.xml")
    assert robot.parent == assets_dir() == scene.parent
    m = mujoco.MjModel.from_xml_path(str(robot))
    assert m.nu == 8 and m.njnt == 8
    pm = pin.buildModelFromMJCF(str(robot))
    assert pm.nq == 8
    for c in CAPSULES:
        for s in names.capsule_sites(c):
            assert pm.existFrame(s), s
            assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s) >= 0


def test_unknown_asset_lists_available():
    import pytest

    with pytest.raises(FileNotFoundError, match="scene.xml"):
        asset_path("nope.xml")


def test_generated_mjcf_is_in_sync_with_generator():
    spec = importlib.util.spec_from_file_location("gen", assets_dir() / "generate_ur5e.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert (assets_dir() / "ur5e.xml").read_text() == gen.build()


def test_published_parameters_are_in_the_model():
    m = mujoco.MjModel.from_xml_path(str(asset_path("ur5e.xml")))
    masses = [m.body(f"link{i}").mass[0] for i in range(1, 7)]
    assert masses == [3.761, 8.058, 2.846, 1.37, 1.3, 0.365]
    tau = [m.actuator(f"motor{i}").ctrlrange[1] for i in range(1, 7)]
    assert tau == [150, 150, 150, 28, 28, 28]
    gripper = sum(m.body(b).mass[0] for b in ("gripper", "finger_left", "finger_right"))
    assert abs(gripper - 0.925) < 1e-12  # Robotiq 2F-85
