#!/usr/bin/python3
"""Generates tasks/pour_tea/scene.xml (the committed file): a teapot with a handle, a spout and a lid, holding
"tea" (small free spheres), and a cup on the table.
MuJoCo 2.2.2 has no fluid: the tea is N_TEA frictionless spheres (condim 1 through their geom priority, so they
flow rather than pile, and each contact costs one constraint row), damped on their free joints (a viscous
liquid). The pot is a square box of box geoms with a fixed lid (the spheres stay in while it is carried and tilted),
a hole at the bottom of its front wall (+x) and two funnel plates inside that narrow its front to the hole, which
opens into the spout: a closed square tube of four plates rising at 45 degrees, 2.3 sphere diameters wide inside, so the
spheres do not jam. Upright, the spout's lip is above the tea; tilted forward by more than ~45 degrees, the tube
runs downhill and the tea pours out of it. The handle (-x) is a loop of three boxes whose outer bar is vertical,
grasped from above. The cup is an open square box. Both stand on sphere feet (see FOOT_R).
Run: /usr/bin/python3 tasks/pour_tea/gen_scene.py > tasks/pour_tea/scene.xml"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from mjcf_scene import TABLE_TOP, f, open_box, world  # noqa: E402

# Teapot, in its body frame: origin at the centre of the bottom face, +x towards the spout, +z up.
POT_IN, WALL, POT_H = 0.09, 0.005, 0.11   # inner width (square), wall/plate thickness, wall top height
HOLE_W = 0.032                            # spout: inner width of the square tube (2.3 sphere diameters)
SPOUT_LEN = 0.092                         # spout: length of the tube along its axis from the wall's mid-plane
SPOUT_Z = 0.03                            # spout: height of the tube's axis at the wall's mid-plane
TUBE_T = 0.004                            # spout: plate thickness
HANDLE_W = 0.015                          # handle: cross-section of its boxes (square)
HANDLE_OUT = 0.045                        # handle: gap between the pot's back wall and its outer bar
HANDLE_Z = (0.015, 0.105)                 # handle: bottom and top of the outer bar
FUNNEL_T = 0.004                          # funnel plates: thickness
KNOB = 0.015                              # lid knob: side (a cube)
# Feet: four spheres under each of the teapot's and the cup's corners, reaching FOOT_DROP below their bottom
# plates. MuJoCo 2.2.2's box-box contact between a thin plate and the table's box, coplanar at some yaws, makes a
# spurious contact ~0.7 m deep that launches the body (the teapot at yaw 55 deg, seed 6, lay on its side before
# the run began); sphere-box contacts have no such case.
FOOT_R, FOOT_DROP = 0.004, 0.002
# Tea.
N_TEA, TEA_R, TEA_MASS = 30, 0.007, 0.0015
TEA_DAMPING = 0.02  # N s/m on each sphere's free joint: a viscous drag (time constant 75 ms), see main()
# Cup: an open box.
CUP_IN, CUP_H = 0.09, 0.08


def feet(prefix, cls, half):
    """Four sphere feet at the corners of a body's bottom plate (half width `half`)."""
    c = half - FOOT_R
    return [f'<geom name="{prefix}_foot{i}" class="{cls}" type="sphere" size="{FOOT_R}" pos="{f([sx * c, sy * c, FOOT_R - FOOT_DROP])}"/>'
            for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1)))]


def teapot_geoms():
    h, t = POT_IN / 2, WALL
    out = h + t
    g = [f'<geom name="pot_bottom" class="pot" type="box" size="{f([out, out, t / 2])}" pos="{f([0, 0, t / 2])}"/>']
    g += feet("pot", "pot", out)
    hz, zc = (POT_H - t) / 2, t + (POT_H - t) / 2
    # Back (-x) and side walls stand on the bottom plate, as tools/mjcf_scene.open_box's.
    g.append(f'<geom name="pot_wall_nx" class="pot" type="box" size="{f([t / 2, out, hz])}" pos="{f([-h - t / 2, 0, zc])}"/>')
    g.append(f'<geom name="pot_wall_py" class="pot" type="box" size="{f([h, t / 2, hz])}" pos="{f([0, h + t / 2, zc])}"/>')
    g.append(f'<geom name="pot_wall_ny" class="pot" type="box" size="{f([h, t / 2, hz])}" pos="{f([0, -h - t / 2, zc])}"/>')
    # Front wall (+x) around the spout's hole: y within ±HOLE_W/2, z from the floor to the tube's top plate.
    c45 = np.cos(np.pi / 4)
    d_plate = HOLE_W / 2 + TUBE_T / 2                 # plate centre offset from the tube's axis
    hole_top = SPOUT_Z + 2 * d_plate * c45            # where the top plate meets the wall's mid-plane
    side_w = (out - HOLE_W / 2) / 2
    xw = h + t / 2
    for s, nm in ((1, "py"), (-1, "ny")):
        g.append(f'<geom name="pot_front_{nm}" class="pot" type="box" size="{f([t / 2, side_w, hz])}" '
                 f'pos="{f([xw, s * (HOLE_W / 2 + side_w), zc])}"/>')
    top_hz = (POT_H - hole_top) / 2
    g.append(f'<geom name="pot_front_top" class="pot" type="box" size="{f([t / 2, HOLE_W / 2, top_hz])}" '
             f'pos="{f([xw, 0, hole_top + top_hz])}"/>')
    # Funnel: two plates, floor to lid, from the hole's edges back to the side walls at 45 degrees, so that tilted
    # forward the pot's front narrows to the hole (a square pot's front corners would keep the spheres beside it).
    fx = HOLE_W / 2                                   # where the plates meet the side walls (x)
    flen = (h - HOLE_W / 2) * np.sqrt(2) / 2
    for s, nm in ((1, "py"), (-1, "ny")):
        g.append(f'<geom name="pot_funnel_{nm}" class="pot" type="box" size="{f([flen, FUNNEL_T / 2, hz])}" '
                 f'pos="{f([(h + fx) / 2, s * (HOLE_W / 2 + h) / 2, zc])}" euler="0 0 {-s * np.pi / 4:.6g}"/>')
    # Lid (fixed) and knob.
    g.append(f'<geom name="pot_lid" class="pot" type="box" size="{f([out, out, t / 2])}" pos="{f([0, 0, POT_H + t / 2])}"/>')
    g.append(f'<geom name="pot_knob" class="pot_trim" type="box" size="{f([KNOB / 2] * 3)}" pos="{f([0, 0, POT_H + t + KNOB / 2])}"/>')
    # Spout: four plates along the axis u = (cos 45, 0, sin 45) through (xw, 0, SPOUT_Z); n = (-sin 45, 0, cos 45).
    # Each plate starts where its centre line crosses the wall's mid-plane (the side plates a little inside).
    u, n = np.array([c45, 0, c45]), np.array([-c45, 0, c45])
    p0 = np.array([xw, 0, SPOUT_Z])
    euler = f'euler="0 {-np.pi / 4:.6g} 0"'
    for name, off, s0, size in (
            ("bottom", -d_plate * n, -d_plate, [None, HOLE_W / 2 + TUBE_T, TUBE_T / 2]),
            ("top", d_plate * n, d_plate, [None, HOLE_W / 2 + TUBE_T, TUBE_T / 2]),
            ("py", np.array([0, d_plate, 0]), -HOLE_W / 2, [None, TUBE_T / 2, HOLE_W / 2]),
            ("ny", np.array([0, -d_plate, 0]), -HOLE_W / 2, [None, TUBE_T / 2, HOLE_W / 2])):
        half = (SPOUT_LEN - s0) / 2
        size[0] = half
        pos = p0 + off + (s0 + half) * u
        g.append(f'<geom name="spout_{name}" class="pot" type="box" size="{f(size)}" pos="{f(pos)}" {euler}/>')
    # Handle: top and bottom arms from the back wall, the outer bar between them.
    hw = HANDLE_W / 2
    xb = -out - HANDLE_OUT - hw                       # outer bar's centre
    arm_hx = (HANDLE_OUT + HANDLE_W) / 2
    for nm, z in (("top", HANDLE_Z[1] - hw), ("bottom", HANDLE_Z[0] + hw)):
        g.append(f'<geom name="handle_{nm}" class="pot_trim" type="box" size="{f([arm_hx, hw, hw])}" '
                 f'pos="{f([-out - arm_hx, 0, z])}"/>')
    bar_hz = (HANDLE_Z[1] - HANDLE_Z[0]) / 2
    g.append(f'<geom name="handle_bar" class="pot_trim" type="box" size="{f([hw, hw, bar_hz])}" '
             f'pos="{f([xb, 0, HANDLE_Z[0] + bar_hz])}"/>')
    return g


def tea_positions():
    """N_TEA sphere centres inside the pot (its frame): square layers 1 mm apart, from the floor up, none in the
    pockets behind the funnel's plates."""
    step, h = 2 * TEA_R + 0.001, POT_IN / 2 - TEA_R - 0.001
    reach = POT_IN / 2 + HOLE_W / 2 - (TEA_R + FUNNEL_T / 2) * np.sqrt(2) - 0.001  # x + |y| in front of the plates
    per = int(np.floor(2 * h / step)) + 1
    xs = [-h + i * step for i in range(per)]
    pts, z = [], WALL + TEA_R + 0.001
    while len(pts) < N_TEA:
        for x in xs:
            for y in xs:
                if len(pts) < N_TEA and x + abs(y) <= reach:
                    pts.append([x, y, z])
        z += step
    return pts


def main():
    pot_pos = np.array([-0.30, -0.18, TABLE_TOP + FOOT_DROP])
    geoms = "\n".join("      " + g for g in teapot_geoms())
    # The tea's viscosity: damping on the spheres' free joints. Frictionless and undamped, the spheres slide down
    # the tilted pot's floor like ice and leave the lip at ~1.3 m/s, landing ~20 cm beyond it, past the cup (seeds 0,
    # 2, 4, 5, 6, 8 of the first eval: 9-14 of 30 in the cup); damped, they leave at a few dm/s and fall into it.
    # The price: they fall at most at m g / c = 0.74 m/s (real tea falls freely).
    tea = "\n".join(
        f'    <body name="tea{i:02d}" pos="{f(pot_pos + p)}"><joint type="free" damping="{TEA_DAMPING}"/>'
        f'<geom class="tea" type="sphere" size="{TEA_R}" mass="{TEA_MASS}"/></body>'
        for i, p in enumerate(tea_positions()))
    cup = "\n".join("      " + g for g in open_box("cup", CUP_IN, CUP_IN, CUP_H, WALL, "cup") + feet("cup", "cup", CUP_IN / 2 + WALL))
    bodies = f"""    <body name="teapot" pos="{f(pot_pos)}">
      <freejoint/>
{geoms}
    </body>
    <body name="cup" pos="{f([-0.22, 0.16, TABLE_TOP + FOOT_DROP])}">
      <freejoint/>
{cup}
    </body>
{tea}"""
    print(world(
        "pour_tea",
        f"Generated by tasks/pour_tea/gen_scene.py; do not edit by hand. A lidded teapot ({POT_IN + 2 * WALL} m square, "
        f"{POT_H} m high; spout towards its +x, handle towards -x) holding {N_TEA} spheres of radius {TEA_R} m (the "
        f"tea), and an open cup ({CUP_IN} m square inside, {CUP_H} m high) on the table (top at z = {TABLE_TOP} m). "
        "The arm(s) and grasp welds are added by sim::compose_scene.",
        {"pot": [0.2, 0.45, 0.75, 1], "pot_trim": [0.12, 0.25, 0.5, 1], "cup": [0.92, 0.92, 0.88, 1],
         "tea": [0.75, 0.45, 0.1, 1]},
        {"pot": 'material="pot" friction="0.8 0.01 0.001" density="800"',
         "pot_trim": 'material="pot_trim" friction="0.8 0.01 0.001" density="800"',
         "cup": 'material="cup" friction="0.8 0.01 0.001" mass="0.06"',
         # Frictionless (condim 1 wins through the priority): the spheres flow as a liquid would.
         "tea": 'material="tea" condim="1" priority="1" solref="0.01 1"'},
        bodies,
        {"vlm": ([0.40, 0.0, 1.55], [-0.18, 0.0, 0.72], 60), "record": ([0.40, -1.05, 1.45], [-0.25, 0.0, 0.85], 55),
         "top": ([-0.2, 0.0, 1.75], [-0.2, 0.001, 0.70], 50)},
        size='nconmax="600" njmax="3000"'))


main()
