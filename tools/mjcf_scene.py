"""Shared pieces of the task scenes' generators (tasks/<task>/gen_scene.py): number formatting, camera look-at,
the common world (floor, table with its top at TABLE_TOP, lights, the three cameras), open boxes built from
box geoms (MuJoCo 2.2.2 has no mesh-free hollow shapes) and cloths of element bodies and tendons (MuJoCo 2.2.2 has
no flex objects). Lengths in metres."""
import numpy as np

TABLE_TOP = 0.685  # m, world z of the table top (the Panda's base stands on it at x = -0.70)


def f(v):
    """Space-separated numbers for MJCF attributes."""
    return " ".join(f"{x:.6g}" for x in v)


def look_at(pos, target):
    """MJCF camera pos and xyaxes looking from pos at target, image up towards world +z."""
    fwd = np.subtract(target, pos, dtype=float)
    fwd /= np.linalg.norm(fwd)
    x = np.cross(fwd, [0, 0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(x, fwd)
    return f'pos="{f(pos)}" xyaxes="{f(list(x) + list(y))}"'


def open_box(prefix, inner_x, inner_y, height, wall, cls, z0=0.0):
    """Geoms of a box open at the top: a bottom plate (thickness `wall`) and four walls around an inner
    inner_x × inner_y area (full sizes), `height` tall from z0 in the body frame."""
    hx, hy, hw = inner_x / 2, inner_y / 2, wall / 2
    g = [f'<geom name="{prefix}_bottom" class="{cls}" type="box" size="{f([hx + wall, hy + wall, hw])}" pos="{f([0, 0, z0 + hw])}"/>']
    # The walls stand on the plate: only the plate touches what the box stands on (MuJoCo 2.2.2's box-box
    # contact between coplanar faces of a yawed box now and then makes a deep spurious contact that launches it).
    hz, zc = (height - wall) / 2, z0 + wall + (height - wall) / 2
    for name, size, pos in [("px", [hw, hy + wall, hz], [hx + hw, 0, zc]), ("nx", [hw, hy + wall, hz], [-hx - hw, 0, zc]),
                            ("py", [hx, hw, hz], [0, hy + hw, zc]), ("ny", [hx, hw, hz], [0, -hy - hw, zc])]:
        g.append(f'<geom name="{prefix}_wall_{name}" class="{cls}" type="box" size="{f(size)}" pos="{f(pos)}"/>')
    return g


def world(model, comment, materials, defaults, bodies, cameras, option="", size=""):
    """The whole MJCF document: `materials` (name -> rgba), `defaults` (class -> geom attributes), `bodies`
    (MJCF text of the task's bodies), `cameras` ({name: (pos, target, fovy)}). `option` adds <option> attributes;
    `size`, if given, a <size> element with these attributes (MuJoCo 2.2.2's contact buffer, nconmax, is 100
    contacts unless a scene raises it)."""
    mats = "\n".join(f'    <material name="{n}" rgba="{f(c)}"/>' for n, c in materials.items())
    defs = "\n".join(f'    <default class="{n}"><geom {a}/></default>' for n, a in defaults.items())
    cams = "\n".join(f'    <camera name="{n}" {look_at(p, t)} fovy="{fov}"/>' for n, (p, t, fov) in cameras.items())
    return f"""<!-- {comment} -->
<mujoco model="{model}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicit" cone="elliptic" impratio="5" {option}/>
{f"  <size {size}/>" + chr(10) if size else ""}  <visual>
    <global offwidth="1280" offheight="960"/>
    <quality shadowsize="2048" offsamples="0"/>
    <map znear="0.01" zfar="20"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".25 .28 .32" rgb2=".2 .22 .25" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="table" rgba=".62 .5 .38 1"/>
{mats}
  </asset>
  <default>
{defs}
  </default>
  <worldbody>
    <light name="key" pos="0.4 -0.4 2.4" dir="-0.3 0.3 -1" diffuse=".8 .8 .8" castshadow="true"/>
    <light name="fill" pos="-0.8 0.8 2.0" dir="0.3 -0.3 -1" diffuse=".4 .4 .4" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor"/>
    <body name="table" pos="-0.25 0 {TABLE_TOP / 2}">
      <geom name="table_top" type="box" size="0.6 0.6 {TABLE_TOP / 2}" material="table" friction="0.8 0.01 0.001"/>
    </body>
{bodies}
{cams}
  </worldbody>
</mujoco>"""


def cloth_node(prefix, r, c, pos, radius, mass, spacing, extra=""):
    """MJCF text of the cloth node <prefix><r>_<c> at pos: a body of the worldbody on three slide joints (it
    translates, never turns, so its flat visual patch stays level), a small collision sphere (class cloth), the patch
    (class cloth_patch, spacing square) and the site its tendons attach to; `extra`, more MJCF inside the body."""
    n = f"{prefix}{r}_{c}"
    return f"""    <body name="{n}" pos="{f(pos)}">
      <joint name="{n}_x" type="slide" axis="1 0 0" class="cloth"/>
      <joint name="{n}_y" type="slide" axis="0 1 0" class="cloth"/>
      <joint name="{n}_z" type="slide" axis="0 0 1" class="cloth"/>
      <geom name="{n}" class="cloth" type="sphere" size="{radius}" mass="{mass}"/>
      <geom class="cloth_patch" type="box" size="{f([spacing / 2, spacing / 2, 0.002])}"/>
      <site name="{n}" size="0.002"/>{extra}
    </body>"""


def cloth_tendons(prefix, nodes, spacing):
    """Spatial tendons (class cloth) with an upper length limit at their rest length between neighbouring nodes of
    `nodes` ((row, col) pairs, in order) and across the diagonals of each cell (four nodes that all exist): the
    cloth does not stretch past its rest length but buckles freely (no compression or bending stiffness)."""
    have = set(nodes)
    tendons = []
    for r, c in nodes:
        for dr, dc in [(0, 1), (1, 0), (1, 1), (1, -1)]:
            n = (r + dr, c + dc)
            if n not in have:
                continue
            if dr and dc and not ((r, c + dc) in have and (r + dr, c) in have):
                continue  # a diagonal only inside a cell of four nodes
            length = spacing * (2 ** 0.5 if dr and dc else 1)
            tendons.append(f'    <spatial class="cloth" range="0 {length:.6g}"><site site="{prefix}{r}_{c}"/>'
                           f'<site site="{prefix}{n[0]}_{n[1]}"/></spatial>')
    return tendons


def with_cloth(doc, tendons, node_material, rgba):
    """The document `world` made, with the cloth defaults (class cloth) and the cloth's `tendons` added.
    Cloth defaults: the joints damped a little (the nodes settle), the spheres (material `node_material`) with the
    table's friction; the tendons' limits soft enough to be solved at the 2 ms step without jitter, and not drawn
    (group 4: the patches show the cloth; drawn, the sweater's 185 tendons overflowed the renderer's 2000 visual
    geoms). Contacts: contype 4, conaffinity 5 meet the table (1, 1) and each other (a fold lies on the cloth
    below), not the arms (contype 2, conaffinity 1): nodes closer than the open hand's 8 cm would hold up its
    descending fingertips, which would press them into the table (seen in fold_garment: the left hand stopped 5 cm
    above the cuff). The fingers pass through the thin cloth; a closing gripper attaches the node (sim::MujocoEnv)."""
    cloth_defaults = f"""    <default class="cloth">
      <joint damping="0.02" armature="0.0001"/>
      <geom material="{node_material}" friction="0.8 0.01 0.001" condim="3" solref="0.004 1" group="3" contype="4" conaffinity="5"/>
      <site group="4"/>
      <tendon limited="true" width="0.002" solreflimit="0.004 1" rgba="{f(rgba)}" group="4"/>
    </default>
"""
    doc = doc.replace("  </default>\n", cloth_defaults + "  </default>\n", 1)
    return doc.replace("</mujoco>", "  <tendon>\n" + "\n".join(tendons) + "\n  </tendon>\n</mujoco>")
