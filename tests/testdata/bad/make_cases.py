#!/usr/bin/env python3
"""Writes the bad-input corpus of tests/testdata/bad/ and its manifest cases.tsv.

Every case is one mrsim command on one hostile or broken input that must exit 2
with one short message naming the file (and, where the problem has one, the
line) and saying what is wrong. tests/experiments/bad_inputs_test.cc runs them.
Run from anywhere: python3 tests/testdata/bad/make_cases.py (the files are
committed; re-run after changing a case).

Manifest columns (tab-separated): arguments (`@/` = this folder), the file the
message must name, the line (`-`: none), a fragment of the message.
"""
import base64
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
REL = "tests/testdata/bad/"
cases = []

EPUCK = "../../../models/epuck.urdf"
QUAD = "../../../models/quadrotor.urdf"


def write(name, text, mode="w"):
    path = os.path.join(HERE, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, mode) as f:
        f.write(text)


def line_of(text, marker):
    for i, l in enumerate(text.split("\n")):
        if marker in l:
            return i + 1
    raise SystemExit("marker not found: " + marker)


def include_of(text, marker):
    """The line of the <include> holding `marker` (robots are reported there)."""
    lines = text.split("\n")
    n = line_of(text, marker)
    while n > 1 and "<include>" not in lines[n - 1]:
        n -= 1
    return n


def case(args, file, line, fragment):
    cases.append((args, file, str(line), fragment))


def box(name, x, y, sx=0.3, sy=0.3, h=0.15):
    return f"""    <model name="{name}">
      <static>true</static>
      <pose>{x} {y} {h / 2} 0 0 0</pose>
      <link name="link">
        <collision name="c"><geometry><box><size>{sx} {sy} {h}</size></box></geometry></collision>
      </link>
    </model>
"""


def ugv(name, x, y, yaw=0, vmax=None):
    v = f"<mrsim:v_max>{vmax}</mrsim:v_max>" if vmax else ""
    return f"""    <include>
      <uri>{EPUCK}</uri>
      <name>{name}</name>
      <pose>{x} {y} 0 0 0 {yaw}</pose>
      <mrsim:ugv><mrsim:type>1</mrsim:type>{v}</mrsim:ugv>
    </include>
"""


def uav(name, x, y, z, waypoints, alt=1.0):
    w = "".join(f"<mrsim:waypoint>{a} {b}</mrsim:waypoint>" for a, b in waypoints)
    return f"""    <include>
      <uri>{QUAD}</uri>
      <name>{name}</name>
      <pose>{x} {y} {z} 0 0 0</pose>
      <mrsim:uav><mrsim:altitude>{alt}</mrsim:altitude>{w}</mrsim:uav>
    </include>
"""


def threat(name, x, y, z=0):
    return f"""    <mrsim:threat name="{name}">
      <mrsim:type>1</mrsim:type>
      <mrsim:position>{x} {y} {z}</mrsim:position>
    </mrsim:threat>
"""


def mission(targets, arrivals, duration=None):
    s = "    <mrsim:mission>\n"
    if duration:
        s += f"      <mrsim:duration>{duration}</mrsim:duration>\n"
    for name, x, y, vel in targets:
        v = f"\n        <mrsim:velocity>{vel[0]} {vel[1]}</mrsim:velocity>" if vel else ""
        s += f"""      <mrsim:rendezvous name="{name}">
        <mrsim:position>{x} {y}</mrsim:position>{v}
      </mrsim:rendezvous>
"""
    for robot, target, t in arrivals:
        tt = f"<mrsim:time>{t}</mrsim:time>" if t is not None else ""
        s += f'      <mrsim:arrival robot="{robot}" target="{target}">{tt}</mrsim:arrival>\n'
    return s + "    </mrsim:mission>\n"


def world(body, arena=1.2, head=""):
    return f"""<?xml version="1.0"?>
{head}<sdf version="1.9" xmlns:mrsim="https://mrsim.dev/sdf/1">
  <world name="bad">
    <mrsim:arena><mrsim:min>-{arena} -{arena}</mrsim:min><mrsim:max>{arena} {arena}</mrsim:max></mrsim:arena>
{body}  </world>
</sdf>
"""


def world_case(name, body, marker, fragment, cmd="world check", **kw):
    text = world(body, **kw)
    write(name, text)
    if not marker:
        line = "-"
    elif marker.startswith("<name>"):
        line = include_of(text, marker)
    else:
        line = line_of(text, marker)
    case(f"{cmd} @/{name}", REL + name, line, fragment)


# ------------------------------------------------------------------ semantic checks of worlds
world_case("robot_in_building.world", box("building1", 0, 0) + ugv("ugv1", 0.02, -0.01),
           "<name>ugv1</name>", 'UGV "ugv1" starts inside obstacle "building1"')
world_case("robot_touching_building.world", box("building1", 0, 0) + ugv("ugv1", 0.17, 0),
           "<name>ugv1</name>", 'starts inside obstacle "building1"')
world_case("robot_in_cylinder.world",
           """    <model name="tank">
      <static>true</static>
      <pose>0.5 0.5 0.2 0 0 0</pose>
      <link name="link"><collision name="c"><geometry><cylinder><radius>0.2</radius><length>0.4</length></cylinder></geometry></collision></link>
    </model>
""" + ugv("ugv1", 0.5, 0.45), "<name>ugv1</name>", 'starts inside obstacle "tank"')
world_case("robot_in_mesh_building.world",
           """    <model name="tower">
      <static>true</static>
      <pose>-0.5 0.5 0 0 0 0</pose>
      <link name="link"><collision name="c"><geometry><mesh><uri>../../../models/meshes/building_block.obj</uri><scale>0.4 0.4 0.3</scale></mesh></geometry></collision></link>
    </model>
""" + ugv("ugv1", -0.5, 0.5), "<name>ugv1</name>", 'starts inside obstacle "tower"')
world_case("robot_sticks_out_of_arena.world", ugv("ugv1", 1.18, 0), "<name>ugv1</name>", "sticks out of the arena")
world_case("robot_outside_arena_far.world", ugv("ugv1", -40, 3), "<name>ugv1</name>", "starts outside the arena")
world_case("robots_overlap.world", ugv("ugv1", 0, 0) + ugv("ugv2", 0.03, 0.02), "<name>ugv2</name>",
           'UGV "ugv2" starts 0.0361 m from UGV "ugv1": their bodies overlap')
world_case("robots_same_start.world", ugv("a", 0.5, 0.5) + ugv("b", 0.5, 0.5), "<name>b</name>", "their bodies overlap")
world_case("target_in_building.world",
           box("building1", -0.6, 0.6) + ugv("ugv1", 0.5, -0.5) + mission([("target", -0.6, 0.6, None)], [("ugv1", "target", 30)]),
           'rendezvous name="target"', 'target "target" at (-0.6, 0.6) is inside or within 0.035 m of obstacle "building1"')
world_case("target_next_to_building.world",
           box("building1", -0.6, 0.6) + ugv("ugv1", 0.5, -0.5) + mission([("target", -0.43, 0.6, None)], [("ugv1", "target", 30)]),
           'rendezvous name="target"', "a robot cannot stand there")
world_case("target_outside_arena.world",
           ugv("ugv1", 0, 0) + mission([("target", 3, 0.2, None)], [("ugv1", "target", 60)]),
           'rendezvous name="target"', 'target "target" at (3, 0.2) is outside the arena')
world_case("moving_target_starts_outside.world",
           ugv("ugv1", 0, 0) + mission([("target", -1.5, 0, (0.02, 0))], [("ugv1", "target", 30)]),
           'rendezvous name="target"', "is outside the arena")
world_case("moving_target_too_fast.world",
           ugv("ugv1", 0, 0) + mission([("target", 1, 1, (-9999, 0))], [("ugv1", "target", 20)]),
           'rendezvous name="target"', "moves at 1e+04 m/s, not slower than UGV \"ugv1\"")
world_case("moving_target_as_fast_as_robot.world",
           ugv("ugv1", 0, 0) + mission([("target", 1, 1, (0, -0.13))], [("ugv1", "target", 5)]),
           'rendezvous name="target"', "not slower than UGV")
world_case("moving_target_leaves_arena.world",
           ugv("ugv1", 0, 0) + mission([("target", 1, 1, (-0.05, 0))], [("ugv1", "target", 50)], duration=60),
           'rendezvous name="target"', "leaves the arena at t = 44 s, before the mission needs it (t = 50 s")
world_case("moving_target_leaves_before_td.world",
           ugv("ugv1", 0, 0) + mission([("target", 0, 1, (0, 0.1))], [("ugv1", "target", 30)]),
           'rendezvous name="target"', "leaves the arena at t = 2 s")
world_case("td_impossible_straight.world",
           ugv("ugv1", -1, -1) + mission([("target", 1, 1, None)], [("ugv1", "target", 5)]),
           "<mrsim:arrival", 't_d = 5 s is impossible: even the straight line (2.83 m) takes 21.8 s')
world_case("td_impossible_faster_robot.world",
           ugv("ugv1", -1, -1, vmax=0.05) + mission([("target", 1, 1, None)], [("ugv1", "target", 40)]),
           "<mrsim:arrival", "at v_max = 0.05 m/s")
wall = box("wall", 0, -0.2, sx=0.1, sy=1.99, h=0.2)
world_case("td_impossible_detour.world",
           wall + ugv("ugv1", -0.3, -0.6) + mission([("target", 0.3, -0.6, None)], [("ugv1", "target", 8)]),
           "<mrsim:arrival", "is impossible: the shortest collision-free path is at least")
ring = (box("n", 0.6, 0.82, sx=0.6, sy=0.1) + box("s", 0.6, 0.38, sx=0.6, sy=0.1) +
        box("e", 0.85, 0.6, sx=0.1, sy=0.5) + box("w", 0.35, 0.6, sx=0.1, sy=0.5))
world_case("target_enclosed.world",
           ring + ugv("ugv1", -0.8, -0.8) + mission([("target", 0.6, 0.6, None)], [("ugv1", "target", 100)]),
           "<mrsim:arrival", "no collision-free path from (-0.8, -0.8) to (0.6, 0.6)")
world_case("robot_enclosed.world",
           ring + ugv("ugv1", 0.6, 0.6) + mission([("target", -0.8, -0.8, None)], [("ugv1", "target", 100)]),
           "<mrsim:arrival", "no collision-free path")
world_case("robot_walled_off_by_arena_edge.world",
           box("barrier", -0.9, 0, sx=0.1, sy=2.4, h=0.2) + ugv("ugv1", -1.1, 0) +
           mission([("target", 0.5, 0, None)], [("ugv1", "target", 60)]),
           "<mrsim:arrival", "no collision-free path")
world_case("threat_in_building.world", box("bunker", 0.4, -0.4) + threat("t1", 0.4, -0.35),
           'threat name="t1"', 'threat "t1" at (0.4, -0.35) is inside obstacle "bunker"')
world_case("threat_outside_arena.world", threat("t1", 0.4, -7), 'threat name="t1"', 'threat "t1" outside the arena')
world_case("uav_starts_outside_arena.world", uav("uav1", 5, 0, 1, [(0, 0)]), "<name>uav1</name>",
           'UAV "uav1" starts outside the arena')
world_case("uav_starts_inside_building.world", box("hangar", 0, 0, h=1.5) + uav("uav1", 0, 0, 0.5, [(1, 1)]),
           "<name>uav1</name>", 'UAV "uav1" starts inside obstacle "hangar"')
world_case("uav_waypoint_in_tower.world", box("tower", 0.5, 0.5, h=2.0) + uav("uav1", -1, -1, 1, [(0, 0), (0.5, 0.5)]),
           "<name>uav1</name>", 'waypoint 2 of UAV "uav1" (0.5, 0.5) at altitude 1 m is inside obstacle "tower"')
world_case("uav_waypoint_outside_arena.world", uav("uav1", -1, -1, 1, [(0, 0), (9, 0)]), "<name>uav1</name>",
           "waypoint 2 of UAV")
world_case("run_robot_in_building.world", box("building1", 0, 0) + ugv("ugv1", 0, 0) +
           mission([("target", 0.8, 0.8, None)], [("ugv1", "target", 30)]),
           "<name>ugv1</name>", "starts inside obstacle", cmd="run")
world_case("run_td_impossible.world",
           ugv("ugv1", -1, -1) + mission([("target", 1, 1, None)], [("ugv1", "target", 3)]),
           "<mrsim:arrival", "is impossible", cmd="run")
world_case("info_target_in_building.world",
           box("b", 0, 0) + ugv("ugv1", 0.8, 0.8) + mission([("target", 0, 0, None)], []),
           'rendezvous name="target"', "a robot cannot stand there", cmd="world info")

# ------------------------------------------------------------------ XML limits and declarations
world_case("doctype_external_entity.world", ugv("ugv1", 0, 0), "<!DOCTYPE",
           "<!DOCTYPE> and <!ENTITY> are not allowed",
           head='<!DOCTYPE sdf [\n  <!ENTITY secret SYSTEM "file:///etc/passwd">\n]>\n')
world_case("doctype_plain.world", ugv("ugv1", 0, 0), "<!DOCTYPE", "not allowed", head="<!DOCTYPE sdf>\n")
world_case("entity_expansion.world", ugv("ugv1", 0, 0), "<!DOCTYPE", "not allowed",
           head='<!DOCTYPE lolz [\n <!ENTITY lol "lol">\n <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">\n]>\n')
text = world(ugv("ugv1", 0, 0)).replace('<sdf version', '<!-- a comment is fine --><!ELEMENT sdf ANY>\n<sdf version')
write("element_declaration.world", text)
case("world check @/element_declaration.world", REL + "element_declaration.world", line_of(text, "<!ELEMENT"), "not allowed")
nest = "<a>" * 40 + "</a>" * 40
text = world("    <model name=\"m\"><static>true</static><link name=\"l\">" + nest + "</link></model>\n")
write("deep_nesting_40.world", text)
case("world check @/deep_nesting_40.world", REL + "deep_nesting_40.world", line_of(text, "<a><a>"), "nested deeper than 32 levels")
big = " ".join(["0.1"] * 50000)
text = world(f"""    <model name="m"><static>true</static><link name="l"><collision name="c"><geometry><box><size>{big}</size></box></geometry></collision></link></model>
""")
write("huge_value.world", text)
case("world check @/huge_value.world", REL + "huge_value.world", line_of(text, "<size>"), "expected 3 positive numbers, got \"0.1 0.1")
write("huge_name_overlap.world", world(ugv("u" * 5000, 0, 0) + ugv("v" * 5000, 0, 0)))
case("world check @/huge_name_overlap.world", REL + "huge_name_overlap.world", "-", "their bodies overlap")

# ------------------------------------------------------------------ mesh and buffer URIs
text = world("""    <model name="m">
      <static>true</static>
      <link name="l"><collision name="c"><geometry><mesh><uri>../meshes/wedge.obj</uri></mesh></geometry></collision></link>
    </model>
""")
write("mesh_uri_climbs_out.world", text)
case("world check @/mesh_uri_climbs_out.world", REL + "mesh_uri_climbs_out.world", line_of(text, "<uri>"),
     "outside the allowed folders")
text = world("""    <model name="m">
      <static>true</static>
      <link name="l"><collision name="c"><geometry><mesh><uri>/usr/share/doc/../../../etc/hostname.obj</uri></mesh></geometry></collision></link>
    </model>
""")
write("mesh_uri_absolute_system.world", text)
case("world check @/mesh_uri_absolute_system.world", REL + "mesh_uri_absolute_system.world", line_of(text, "<uri>"), "mesh")

# A glTF whose buffer climbs out of the world's tree to a file of valid floats.
g = json.load(open(os.path.join(HERE, "../meshes/cube.gltf")))
data = base64.b64decode(g["buffers"][0]["uri"].split(",", 1)[1])
with open(os.path.join(HERE, "../meshes/outside_buffer.bin"), "wb") as f:
    f.write(data)
g["buffers"][0]["uri"] = "../../meshes/outside_buffer.bin"
write("assets/buffer_climbs_out.gltf", json.dumps(g))
g["buffers"][0]["uri"] = "/etc/passwd"
write("assets/buffer_system_file.gltf", json.dumps(g))
g["buffers"][0]["uri"] = "file:///etc/passwd"
write("assets/buffer_file_uri.gltf", json.dumps(g))
for name, gl in [("gltf_buffer_climbs_out", "buffer_climbs_out"), ("gltf_buffer_system_file", "buffer_system_file"),
                 ("gltf_buffer_file_uri", "buffer_file_uri")]:
    text = world(f"""    <model name="m">
      <static>true</static>
      <link name="l"><collision name="c"><geometry><mesh><uri>assets/{gl}.gltf</uri></mesh></geometry></collision></link>
    </model>
""")
    write(name + ".world", text)
    case(f"world check @/{name}.world", REL + name + ".world", line_of(text, "<uri>"),
         "outside the allowed folders" if gl == "buffer_climbs_out" else "refers to")
# glTF files whose declared sizes are inconsistent: assimp trusts them.
g = json.load(open(os.path.join(HERE, "../meshes/cube.gltf")))
bad_gltf = {}
g2 = json.loads(json.dumps(g)); del g2["accessors"][0]["componentType"]
bad_gltf["gltf_no_component_type"] = (g2, "accessors[0]: componentType missing")
g2 = json.loads(json.dumps(g)); g2["accessors"][1]["count"] = 1000000
bad_gltf["gltf_accessor_past_view"] = (g2, "accessors[1]: 1000000 elements")
g2 = json.loads(json.dumps(g)); g2["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
bad_gltf["gltf_node_cycle"] = (g2, "cycle of children")
for name, (gl, frag) in bad_gltf.items():
    write("assets/" + name + ".gltf", json.dumps(gl))
    text = world(f"""    <model name="m">
      <static>true</static>
      <link name="l"><collision name="c"><geometry><mesh><uri>assets/{name}.gltf</uri></mesh></geometry></collision></link>
    </model>
""")
    write(name + ".world", text)
    case(f"world check @/{name}.world", REL + name + ".world", line_of(text, "<uri>"), frag)
if not os.path.lexists(os.path.join(HERE, "assets/link_out.obj")):
    os.symlink("../../meshes/wedge.obj", os.path.join(HERE, "assets/link_out.obj"))
text = world("""    <model name="m">
      <static>true</static>
      <link name="l"><collision name="c"><geometry><mesh><uri>assets/link_out.obj</uri></mesh></geometry></collision></link>
    </model>
""")
write("mesh_symlink_out.world", text)
case("world check @/mesh_symlink_out.world", REL + "mesh_symlink_out.world", line_of(text, "<uri>"), "outside the allowed folders")

# URDFs: declarations, depth, meshes out of their tree.
urdf_ok = open(os.path.join(HERE, "../../../models/epuck.urdf")).read()
write("assets/doctype.urdf", urdf_ok.replace("<robot", '<!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/shadow">]>\n<robot', 1))
write("assets/deep.urdf", '<?xml version="1.0"?>\n<robot name="r">' + "<x>" * 50 + "</x>" * 50 + "</robot>\n")
write("assets/mesh_out.urdf", '<?xml version="1.0"?>\n<robot name="r">\n  <link name="base">\n    <collision><geometry><mesh filename="../../meshes/wedge.obj"/></geometry></collision>\n  </link>\n</robot>\n')
for name, u, frag in [("urdf_doctype", "doctype.urdf", "not allowed"), ("urdf_deep_50", "deep.urdf", "nested deeper than 32"),
                      ("urdf_mesh_out", "mesh_out.urdf", "outside the allowed folders")]:
    text = world(f"""    <include>
      <uri>assets/{u}</uri>
      <name>ugv1</name>
      <mrsim:ugv/>
    </include>
""")
    write(name + ".world", text)
    case(f"world check @/{name}.world", REL + "assets/" + u, "-", frag)
# A valid robot model outside the world's tree and the models folder.
text = world("""    <include>
      <uri>../../fuzz/corpus/urdf/epuck.urdf</uri>
      <name>ugv1</name>
      <mrsim:ugv/>
    </include>
""")
write("urdf_include_outside.world", text)
case("world check @/urdf_include_outside.world", REL + "urdf_include_outside.world", line_of(text, "<uri>"),
     "outside the allowed folders")
doctype = open(os.path.join(HERE, "assets/doctype.urdf")).read()
case("world check @/assets/doctype.urdf", REL + "assets/doctype.urdf", line_of(doctype, "<!DOCTYPE"), "not allowed")

# ------------------------------------------------------------------ files that are not files
case("world check /dev/zero", "/dev/zero", "-", "world file is not a regular file")
case("world check @/", REL, "-", "is a directory")
case("plan /dev/zero", "/dev/zero", "-", "is not a regular file")
case("cbba /dev/zero", "/dev/zero", "-", "is not a regular file")
case("plan /dev/stdin", "/dev/stdin", "-", "is not a regular file")
text = world("""    <include>
      <uri>/dev/zero</uri>
      <name>ugv1</name>
      <mrsim:ugv/>
    </include>
""")
write("include_dev_zero.world", text)
case("world check @/include_dev_zero.world", REL + "include_dev_zero.world", line_of(text, "<uri>"), "outside the allowed folders")
text = world("""    <include>
      <uri>assets</uri>
      <name>ugv1</name>
      <mrsim:ugv/>
    </include>
""")
write("include_directory.world", text)
case("world check @/include_directory.world", REL + "include_directory.world", line_of(text, "<uri>"), "URDF file is a directory, expected a file")
case("plan @/", REL, "-", "is a directory")
case("plan @/no_such_problem.json", REL + "no_such_problem.json", "-", "not found")

# ------------------------------------------------------------------ plan problems
base = {"start": [-0.8, -0.8], "goal": [0.9, 0.9], "v_max": 0.13, "w_max_deg": 135, "nodes": 12,
        "particles": 20, "iterations": 10}


def plan_case(name, edit=None, raw=None, fragment="", line="-"):
    if raw is None:
        p = dict(base)
        edit(p)
        raw = json.dumps(p)
    write(name, raw)
    case(f"plan @/{name}", REL + name, line, fragment)


def deep(n):
    return "[" * n + "]" * n


plan_case("plan_deep_array.json", raw='{"start": ' + deep(5000) + ', "goal": [1, 1]}',
          fragment="arrays and objects nested deeper than 32 levels", line=1)
plan_case("plan_deep_object.json", raw='{"comment":\n' + '{"a":' * 20000 + "1" + "}" * 20000 + "}",
          fragment="nested deeper than 32", line=2)
plan_case("plan_deep_unknown_field.json", raw='{"start": [0, 0], "goal": [1, 1], "v_max": 0.1, "w_max_deg": 90, "x": ' + deep(33) + "}",
          fragment="nested deeper than 32", line=1)
plan_case("plan_nodes_1e6.json", lambda p: p.update(nodes=1000000), fragment="nodes: expected an integer in [2, 100], got 1000000")
plan_case("plan_particles_1e6.json", lambda p: p.update(particles=1000000), fragment="particles: expected an integer in [1, 10000]")
plan_case("plan_iterations_1e6.json", lambda p: p.update(iterations=1000000), fragment="iterations: expected an integer in [1, 10000]")
plan_case("plan_work_too_large.json", lambda p: p.update(particles=10000, iterations=10000, nodes=24),
          fragment="exceeds the limit 5e+08")
plan_case("plan_amplitude_1e300.json", lambda p: p.update(amplitude=1e300), fragment="amplitude: expected a number in [0, 100], got 1e+300")
plan_case("plan_harmonics_huge.json", lambda p: p.update(harmonics=5000), fragment="harmonics: expected an integer in [0, 50]")
plan_case("plan_nodes_fraction.json", lambda p: p.update(nodes=24.5), fragment="nodes: expected an integer, got 24.5")
plan_case("plan_nodes_string.json", lambda p: p.update(nodes="24"), fragment="nodes: expected an integer, got \"24\"")
plan_case("plan_huge_array_in_field.json", lambda p: p.update(v_max=[0] * 100000),
          fragment="v_max: expected a number, got array")
plan_case("plan_huge_array_positive.json", lambda p: p.update(particles=[1] * 100000),
          fragment="particles: expected an integer, got an array of 100000 elements")
plan_case("plan_huge_string.json", lambda p: p.update(nodes="9" * 100000),
          fragment='nodes: expected an integer, got "9999999999')
plan_case("plan_huge_key.json", lambda p: p.update({"k" * 200000: 1}), fragment="unknown field")
plan_case("plan_start_1e300.json", lambda p: p.update(start=[1e300, 0]), fragment="start[0]: expected a number in [-1e+06, 1e+06]")
plan_case("plan_number_overflow.json", raw='{"start": [1e999, 0], "goal": [1, 1], "v_max": 0.1, "w_max_deg": 90}',
          fragment="number overflow parsing '1e999'")
plan_case("plan_v_max_huge.json", lambda p: p.update(v_max=1e6), fragment="v_max: expected at most 100 m/s")
plan_case("plan_negative_radius.json", lambda p: p.update(obstacles=[{"center": [0, 0], "radius": -1}]),
          fragment="obstacles[0].radius: expected a number in [1e-09, 1e+06], got -1")
plan_case("plan_goal_in_obstacle.json", lambda p: p.update(obstacles=[{"center": [0.9, 0.9], "radius": 0.2}]),
          fragment="goal: lies inside the safe radius of obstacles[0]")
plan_case("plan_too_many_teammates.json", lambda p: p.update(teammates=[[{"t": 0, "x": 0, "y": 0}]] * 101),
          fragment="more than 100 teammates")
plan_case("plan_weight_inf.json", lambda p: p.update(weights={"C1": 1e13}), fragment="weights.C1: expected a number in [0, 1e+12]")
plan_case("plan_time_scale_zero.json", lambda p: p.update(weights={"risk_time_s": 0}), fragment="length and time scales")
plan_case("plan_arrival_before_start.json", lambda p: p.update(arrival_time_s=-5), fragment="must be later than t0_s")
plan_case("plan_top_level_array.json", raw="[1, 2, 3]", fragment="expected a JSON object")
plan_case("plan_trailing_garbage.json", raw=json.dumps(base) + "\n}", fragment="invalid JSON", line=2)
plan_case("plan_binary.json", raw="\x00\x01\x02\xff" * 64, fragment="invalid JSON", line=1)
plan_case("plan_empty.json", raw="", fragment="invalid JSON", line=1)
plan_case("plan_huge_bad_token.json", raw='{"start": ' + "t" * 100000 + "}", fragment="invalid JSON", line=1)

# ------------------------------------------------------------------ CBBA instances
cb = json.load(open(os.path.join(HERE, "../../../experiments/problems/cbba_example.json")))


def cbba_case(name, edit=None, raw=None, fragment="", line="-"):
    if raw is None:
        c = json.loads(json.dumps(cb))
        edit(c)
        raw = json.dumps(c)
    write(name, raw)
    case(f"cbba @/{name}", REL + name, line, fragment)


cbba_case("cbba_zero_agents.json", lambda c: c.update(agents=[]), fragment="agents: expected at least one agent")
cbba_case("cbba_1000_agents.json", lambda c: c.update(agents=[{"id": i, "type": 1, "position": [i, 0]} for i in range(1000)]),
          fragment="more than 200 agents (1000)")
cbba_case("cbba_agents_times_tasks.json",
          lambda c: c.update(agents=[{"id": i, "type": 1, "position": [i, 0]} for i in range(200)],
                             tasks=[{"id": i, "type": 1, "position": [0, i]} for i in range(600)]),
          fragment="agents x tasks = 120000 exceeds the limit 100000")
cbba_case("cbba_2001_tasks.json", lambda c: c.update(tasks=[{"id": i, "type": 1, "position": [0, i]} for i in range(2001)]),
          fragment="more than 2000 tasks (2001)")
cbba_case("cbba_max_tasks_huge.json", lambda c: c.update(max_tasks=1000000), fragment="max_tasks: expected an integer in [1, 50]")
cbba_case("cbba_deep.json", raw='{"agents": ' + deep(100000) + "}", fragment="nested deeper than 32", line=1)
cbba_case("cbba_type_4.json", lambda c: c["agents"][0].update(type=4), fragment="agents[0].type: expected a type 1, 2 or 3")
cbba_case("cbba_negative_score.json", lambda c: c["scoring_matrix"][1].__setitem__(1, -2),
          fragment="scoring_matrix[1][1]: expected a number in [0, 1e+09]")
cbba_case("cbba_duplicate_id.json", lambda c: c["tasks"][1].update(id=c["tasks"][0]["id"]), fragment="duplicate id")
cbba_case("cbba_adjacency_size.json", lambda c: c.update(network={"adjacency": [[0, 1], [1, 0]]}),
          fragment="network.adjacency: expected one row per agent")
cbba_case("cbba_message_loss_1.json", lambda c: c.update(message_loss=1), fragment="message_loss: expected a number in [0, 1)")
cbba_case("cbba_position_huge.json", lambda c: c["tasks"][0].update(position=[0, 1e200]), fragment="tasks[0].position[1]")
cbba_case("cbba_id_huge.json", lambda c: c["tasks"][0].update(id=2 ** 63), fragment="tasks[0].id: expected an integer in [0, 1000000]")

# ------------------------------------------------------------------ world generate
case("world generate --seed 1 --size 10000x10000 --buildings 100000 -o %T/big.world", "--buildings", "-",
     "make a world file larger than 64 MiB")

with open(os.path.join(HERE, "cases.tsv"), "w") as f:
    f.write("# args\tfile named\tline\tmessage fragment   (written by make_cases.py)\n")
    for c in cases:
        f.write("\t".join(c) + "\n")
print(len(cases), "cases")
