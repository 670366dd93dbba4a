"""The module's worlds, planners and frames against the CLI and hand-made
expectations."""
import json
import math

import numpy as np
import pytest

import mrsim
from conftest import repo, run_cli

RENDEZVOUS = repo("worlds", "rendezvous.world")
ENGAGEMENT = repo("worlds", "engagement.world")

BAD_WORLD = """<?xml version="1.0"?>
<sdf version="1.9">
  <world name="bad">
    <model name="box">
      <static>true</static>
      <link name="l"><collision name="c"><geometry><box><size>0.1 -2 0.3</size></box></geometry></collision></link>
    </model>
  </world>
</sdf>
"""


def test_load_world_gives_the_world_files_robots():
    model = mrsim.load_world(RENDEZVOUS)
    assert model.ugv_names == ["ugv1", "ugv2", "ugv3"]
    info = model.info
    assert info["mission"]["rendezvous"] and len(info["mission"]["arrivals"]) == 3
    assert info["dt_s"] > 0


def test_bad_world_raises_input_error_with_file_and_line(tmp_path):
    bad = tmp_path / "bad.world"
    bad.write_text(BAD_WORLD)
    with pytest.raises(mrsim.InputError) as e:
        mrsim.load_world(str(bad))
    assert f"{bad}:6:" in str(e.value)  # the <size> is on line 6
    assert isinstance(e.value, ValueError) and isinstance(e.value, mrsim.Error)
    files_lines = [(d[0], d[1]) for d in e.value.diagnostics]
    assert (str(bad), 6) in files_lines
    errors, _ = mrsim.check_world(str(bad))
    assert errors and errors[0].startswith(f"{bad}:6:")
    assert mrsim.check_world(RENDEZVOUS)[0] == []


def test_missing_world_file_is_input_error(tmp_path):
    with pytest.raises(mrsim.InputError) as e:
        mrsim.load_world(str(tmp_path / "none.world"))
    assert "none.world" in str(e.value)


def test_world_steps_replay_and_reset():
    model = mrsim.load_world(RENDEZVOUS)
    a = mrsim.World(model, seed=3, physics="bullet")
    b = mrsim.World(model, seed=3, physics="bullet")
    cmd = np.array([[0.1, 0.2], [0.05, -0.3], [0.12, 0.0]])
    for w in (a, b):
        w.set_commands(cmd)
        w.step(100)
    assert a.state_hash == b.state_hash
    assert a.step_count == 100 and math.isclose(a.time_s, 100 * a.dt_s)
    s = a.ugv_states()
    assert s.shape == (3, 6) and s.dtype == np.float64
    start = np.array([u["pose"][:2] for u in model.info["ugvs"]])
    # Each robot moved forward by about v * t (0.5 s at 0.1, 0.05, 0.12 m/s).
    moved = np.hypot(*(s[:, :2] - start).T)
    np.testing.assert_allclose(moved, [0.05, 0.025, 0.06], atol=0.012)
    assert np.all(s[:, 5] == 1)  # all alive
    a.reset(3)
    fresh = mrsim.World(model, seed=3, physics="bullet")
    assert a.state_hash == fresh.state_hash and a.step_count == 0


def test_world_bad_commands_are_input_errors():
    w = mrsim.World(mrsim.load_world(RENDEZVOUS), physics="kinematic")
    with pytest.raises(mrsim.InputError, match=r"\(3, 2\)"):
        w.set_commands(np.zeros((2, 2)))
    with pytest.raises(mrsim.Error, match="finite"):
        w.set_commands(np.array([[np.nan, 0], [0, 0], [0, 0]]))
    with pytest.raises(mrsim.InputError, match="physics"):
        mrsim.World(w.model, physics="ode")


def test_engagement_world_states_and_threat_map():
    model = mrsim.load_world(ENGAGEMENT)
    w = mrsim.World(model, seed=1, physics="kinematic", engagement=True)
    threats = w.threat_states()
    expected = np.array([t["position"] + [t["type"], 1.0] for t in model.info["threats"]])
    np.testing.assert_array_equal(threats, expected)
    assert w.uav_states().shape == (len(model.info["uavs"]), 10)
    p = w.threat_map()
    assert p.ndim == 2 and math.isclose(p.sum(), 1.0, rel_tol=1e-9)  # probabilities over the cells


def test_visibility_maps_see_the_threats_own_cell():
    model = mrsim.load_world(repo("worlds", "urban_mesh.world"))
    assert model.info["threats"]
    v = mrsim.visibility_maps(model, cell_m=0.02)
    assert v["maps"].shape[0] == len(model.info["threats"])
    assert v["common"].shape == v["maps"].shape[1:]
    for j, t in enumerate(model.info["threats"]):
        i = int((t["position"][0] - v["origin"][0]) / v["cell_m"])
        k = int((t["position"][1] - v["origin"][1]) / v["cell_m"])
        assert v["maps"][j, k, i] == 1
    # (2.15): the common map is the union of the live threats' maps.
    np.testing.assert_array_equal(v["common"], v["maps"].max(axis=0))
    # The sweep differs from the exact outline only along shadow edges.
    s = mrsim.visibility_maps(model, cell_m=0.02, method="sweep")
    assert s["maps"].shape == v["maps"].shape
    assert 0 < (s["maps"] != v["maps"]).mean() < 0.01
    with pytest.raises(mrsim.InputError, match="outline"):
        mrsim.visibility_maps(model, cell_m=0.02, method="exact")


def test_plan_matches_the_cli(mrsim_binary, tmp_path):
    path = repo("experiments", "problems", "urban13_rendezvous.json")
    with open(path) as f:
        problem = json.load(f)
    problem["particles"] = 40
    problem["iterations"] = 30
    got = mrsim.plan(problem, seed=2)
    small = str(tmp_path / "plan.json")
    with open(small, "w") as f:
        json.dump(problem, f)
    cli = json.loads(run_cli(mrsim_binary, "plan", small, "--seed", "2").stdout)
    for k in ("plan_time_ms",):
        got.pop(k), cli.pop(k)
    assert got == cli


def test_plan_bad_input_names_the_field():
    with pytest.raises(mrsim.InputError, match="v_max"):
        mrsim.plan({"start": [0, 0], "goal": [1, 1], "w_max_deg": 90})
    with pytest.raises(mrsim.InputError, match="finite"):
        mrsim.plan({"start": [0, float("nan")], "goal": [1, 1], "v_max": 1, "w_max_deg": 90})
    with pytest.raises(TypeError):
        mrsim.plan(42)


def test_cbba_matches_the_cli(mrsim_binary):
    path = repo("experiments", "problems", "cbba_example.json")
    with open(path) as f:
        instance = json.load(f)
    assert mrsim.cbba(instance) == json.loads(run_cli(mrsim_binary, "cbba", path).stdout)
    assert mrsim.cbba(path) == mrsim.cbba(instance)
    with pytest.raises(mrsim.InputError, match="scoring_matrix"):
        mrsim.cbba({k: v for k, v in instance.items() if k != "scoring_matrix"})


def test_frames_are_numpy_images_of_the_world():
    model = mrsim.load_world(RENDEZVOUS)
    w = mrsim.World(model, physics="kinematic")
    top = mrsim.Renderer(model, "top")
    a = top.render(w, 320, 240)
    assert a.shape == (240, 320, 3) and a.dtype == np.uint8
    assert len(np.unique(a.reshape(-1, 3), axis=0)) > 10  # not a blank frame
    w.set_commands(np.array([[0.13, 0.0]] * 3))
    w.step(400)
    b = top.render(w, 320, 240)
    assert np.any(a != b)  # the robots moved
    p = mrsim.Renderer(model, "perspective").render(w, 160, 120)
    assert p.shape == (120, 160, 3)
    with pytest.raises(mrsim.InputError, match="view"):
        mrsim.Renderer(model, "side")
    other = mrsim.World(mrsim.load_world(ENGAGEMENT), physics="kinematic")
    with pytest.raises(mrsim.InputError, match="another model"):
        top.render(other)
