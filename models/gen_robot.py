#!/usr/bin/python3
"""Writes one robot's folder models/NAME/ from its URDF models/NAME/urdf/NAME.urdf:

  /usr/bin/python3 models/gen_robot.py aliengo
  /usr/bin/python3 models/gen_robot.py go2

- NAME.xml    the MJCF for MuJoCo 2.2.2 (free trunk, lumped links, primitive collision
              geometry, torque-limited motors, foot touch and IMU sensors);
- scene.xml   the bbq scene: that robot, a floor and a free tennis ball with its contact pairs;
- robot.yaml  the robot's figures for the C++ side: a config overlay with one section `robot:`
              (the fields of RobotParams, src/bbq/model/params.h), every figure computed here
              from the URDF, and in `bodies` the MJCF's rigid-body tree (each body's mass,
              CoM, inertia tensor, joint origin and axis; the centroidal estimate's model,
              src/bbq/model/centroidal.h).

What it does with the URDF:
- Every link attached by a `fixed` joint (rotors, feet, IMU, head, camera, ...) is lumped into
  the body that owns it (the link of the nearest moving joint above it, or the root): masses
  add, the CoM is the mass-weighted mean, inertias are rotated into the body frame (R I R^T) and
  shifted to the new CoM with the parallel-axis theorem (I = sum_i I_i + m_i (|d_i|^2 E - d_i
  d_i^T)). Fixed joints may carry a rotation (Go2's calflower, radar); the moving joints and
  the IMU may not (checked), so bodies carry no quat. URDF attributes MuJoCo does not know
  (`dont_collapse`) and visuals (meshes, `<material>`) are ignored.
- Inertias are written as `fullinertia` (products of inertia kept).
- Collision geometry is primitive and comes from the URDF's collision elements of the links
  listed per robot below (trunk box, hip cylinder, foot sphere, and for Go2 the head, thigh box
  and calf cylinders), with their poses; where the URDF's shape is replaced (Aliengo's thigh and
  calf boxes), the capsule radius is a per-robot figure below.
- Joint axes, offsets and limits as in the URDF; a `continuous` joint stays unlimited. Damping
  and friction loss are the shipped defaults of config/default.yaml (sim section), armature
  (reflected rotor inertia) the per-robot figure below; the harness (src/bbq/sim) overwrites
  them from config at load time, so these values matter only to the viewer.
- Motors are torque-limited (ctrlrange = URDF effort).
No numpy: plain Python 3 so it runs on any machine.
"""
import math
import os
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
LEGS = ["FR", "FL", "RR", "RL"]  # Unitree order, as in src/bbq/control/robot_state.h

# Per-robot inputs: what the URDF does not say.
#   title        name in comments.
#   armature     reflected rotor inertia per joint kind, kg m^2, and its source.
#   collisions   per body kind, the URDF links (with {leg}) whose <collision> elements become
#                geoms, or a capsule radius (m) that replaces the URDF's shape along the link.
#                The foot sphere is always the collision of {leg}_foot.
ROBOTS = {
    "aliengo": dict(
        title="Unitree Aliengo",
        # The URDF's rotor spin inertia (hip/thigh 1.387e-4, calf 1.330e-4 kg m^2) times the
        # square of a gear ratio the URDF does not give, assumed N = 8.66 (hip, thigh) and 13.0
        # (calf): the figures the simulation used before the robot description (session 8).
        armature=dict(hip=0.0104, thigh=0.0104, calf=0.0225),
        # The URDF's thigh and calf collisions are boxes along the link; we use capsules (the
        # calf's stops short of the foot sphere so only the foot touches flat ground).
        collisions=dict(trunk=["trunk"], hip=["{leg}_hip"], thigh=0.02, calf=0.012),
    ),
    "go2": dict(
        title="Unitree Go2",
        # MuJoCo Menagerie, unitree_go2/go2.xml (google-deepmind/mujoco_menagerie, commit
        # 2ffe3e33bbf5785a4c5a2290dd909b7a051845bf): default class "go2", joint armature="0.01",
        # inherited by every joint (hip, thigh, calf). (mjlab's Go2 instead derives 0.0040 and
        # 0.0091 from the URDF rotor 1.11842e-4 and assumed gear ratios 6 and 9.)
        armature=dict(hip=0.01, thigh=0.01, calf=0.01),
        # All from the URDF: trunk box and the head's cylinder and sphere; the thigh's box; the
        # calf's three cylinders (calf, calflower, calflower1: the lower two are fixed links).
        collisions=dict(trunk=["base", "Head_upper", "Head_lower"], hip=["{leg}_hip"],
                        thigh=["{leg}_thigh"],
                        calf=["{leg}_calf", "{leg}_calflower", "{leg}_calflower1"]),
    ),
}

# Generator choices shared by every robot (not robot figures).
TRUNK_START_HEIGHT = 0.5  # m, trunk origin above the floor at qpos0 (legs straight)
TOUCH_MARGIN = 0.0035     # m, the foot's touch-sensor sphere is this much larger than the foot
# The poses robot.yaml's CoM and inertias are computed in; they must be config/default.yaml's
# planner.leg_extension_max and control.stand.crouch_fraction (a config that changes those
# keeps these figures of the robot: the planner's CoM offsets then hold only approximately).
TAKEOFF_REACH = 0.8       # hip-to-foot distance / (thigh + calf) in the take-off pose
CROUCH_REACH = 0.5        # the same in the crouch pose
CONTINUOUS_RANGE = [-6.2832, 6.2832]  # rad, written in robot.yaml for a continuous joint

# robot.yaml: field, unit, range as in RobotParams::visit (src/bbq/model/params.h); the last
# eight are new fields (rad, kg m^2 and m: ranges ours).
FIELDS = [
    ("mass", "kg", "1, 200"),
    ("inertia_xx", "kg m^2", "0.001, 100"),
    ("inertia_yy", "kg m^2", "0.001, 100"),
    ("inertia_zz", "kg m^2", "0.001, 100"),
    ("hip_x", "m", "0.01, 2"),
    ("hip_y", "m", "0, 1"),
    ("thigh_offset_y", "m", "0, 1"),
    ("thigh_length", "m", "0.01, 2"),
    ("calf_length", "m", "0.01, 2"),
    ("foot_radius", "m", "0, 0.2"),
    ("trunk_length", "m", "0.01, 3"),
    ("trunk_width", "m", "0.01, 3"),
    ("trunk_height", "m", "0.01, 3"),
    ("contact_height", "m", "0, 1"),
    ("takeoff_com_x", "m", "-0.5, 0.5"),
    ("takeoff_com_z", "m", "-0.5, 0.5"),
    ("thigh_mass", "kg", "0, 100"),
    ("thigh_com_x", "m", "-1, 1"),
    ("thigh_com_z", "m", "-1, 1"),
    ("calf_mass", "kg", "0, 100"),
    ("calf_com_x", "m", "-1, 1"),
    ("calf_com_z", "m", "-1, 1"),
    ("hip_thigh_torque_limit", "N m", "0.1, 1000"),
    ("calf_torque_limit", "N m", "0.1, 1000"),
    ("hip_thigh_speed_limit", "rad/s", "0.1, 1000"),
    ("calf_speed_limit", "rad/s", "0.1, 1000"),
    ("hip_range", "rad", "-6.2832, 6.2832"),
    ("thigh_front_range", "rad", "-6.2832, 6.2832"),
    ("thigh_rear_range", "rad", "-6.2832, 6.2832"),
    ("calf_range", "rad", "-6.2832, 6.2832"),
    ("armature_hip_thigh", "kg m^2", "0, 1"),
    ("armature_calf", "kg m^2", "0, 1"),
    ("crouch_com_x", "m", "-0.5, 0.5"),
    ("crouch_com_z", "m", "-0.5, 0.5"),
]

# --- 3-vectors, 3x3 matrices and rigid transforms (R, p), plain lists --------------------------
IDENTITY = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def vec(s):
    return [float(x) for x in s.split()]


def add(a, b):
    return [a[k] + b[k] for k in range(3)]


def sub(a, b):
    return [a[k] - b[k] for k in range(3)]


def mul_mv(R, v):
    return [sum(R[r][k] * v[k] for k in range(3)) for r in range(3)]


def mul_mm(A, B):
    return [[sum(A[r][k] * B[k][s] for k in range(3)) for s in range(3)] for r in range(3)]


def transpose(A):
    return [[A[s][r] for s in range(3)] for r in range(3)]


def is_identity(R):
    return R == IDENTITY


def rpy_matrix(rpy):
    """URDF fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    if rpy == [0.0, 0.0, 0.0]:
        return [row[:] for row in IDENTITY]
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def axis_angle(axis, q):
    """Rotation by q about a unit axis (Rodrigues)."""
    x, y, z = axis
    c, s, t = math.cos(q), math.sin(q), 1.0 - math.cos(q)
    return [[c + t * x * x, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, c + t * y * y, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, c + t * z * z]]


def compose(T1, T2):
    """(R1, p1) (R2, p2) = (R1 R2, p1 + R1 p2)."""
    return mul_mm(T1[0], T2[0]), add(T1[1], mul_mv(T1[0], T2[1]))


def quat(R):
    """Unit quaternion (w, x, y, z) of a rotation matrix, w >= 0."""
    t = R[0][0] + R[1][1] + R[2][2]
    if t > 0.0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [0.25 * s, (R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s]
    elif R[0][0] > R[1][1] and R[0][0] > R[2][2]:
        s = 2.0 * math.sqrt(1.0 + R[0][0] - R[1][1] - R[2][2])
        q = [(R[2][1] - R[1][2]) / s, 0.25 * s, (R[0][1] + R[1][0]) / s, (R[0][2] + R[2][0]) / s]
    elif R[1][1] > R[2][2]:
        s = 2.0 * math.sqrt(1.0 + R[1][1] - R[0][0] - R[2][2])
        q = [(R[0][2] - R[2][0]) / s, (R[0][1] + R[1][0]) / s, 0.25 * s, (R[1][2] + R[2][1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + R[2][2] - R[0][0] - R[1][1])
        q = [(R[1][0] - R[0][1]) / s, (R[0][2] + R[2][0]) / s, (R[1][2] + R[2][1]) / s, 0.25 * s]
    return q if q[0] >= 0.0 else [-x for x in q]


def clean(v, eps=1e-12):
    """Rounding residue of rotations (cos(pi/2) = 6e-17) to exact zeros."""
    return [0.0 if abs(x) < eps else x for x in v]


# --- URDF ------------------------------------------------------------------------------------
def origin(elem):
    o = elem.find("origin") if elem is not None else None
    xyz = vec(o.get("xyz", "0 0 0")) if o is not None else [0.0, 0.0, 0.0]
    rpy = vec(o.get("rpy", "0 0 0")) if o is not None else [0.0, 0.0, 0.0]
    return xyz, rpy


def parse(path):
    """links: name -> dict(inertial=(m, com, I) or None, collisions=[(shape, dims, (R, p))]);
    joints: list in document order of dict(name, type, parent, child, T=(R, p), axis, limit)."""
    root = ET.parse(path).getroot()
    links = {}
    for l in root.findall("link"):
        name = l.get("name")
        inertial = None
        inert = l.find("inertial")
        if inert is not None:
            xyz, rpy = origin(inert)
            i = inert.find("inertia").attrib
            I = [[float(i["ixx"]), float(i["ixy"]), float(i["ixz"])],
                 [float(i["ixy"]), float(i["iyy"]), float(i["iyz"])],
                 [float(i["ixz"]), float(i["iyz"]), float(i["izz"])]]
            R = rpy_matrix(rpy)
            if not is_identity(R):  # inertia given in a rotated frame: into the link frame
                I = mul_mm(mul_mm(R, I), transpose(R))
            inertial = (float(inert.find("mass").get("value")), xyz, I)
        collisions = []
        for c in l.findall("collision"):
            xyz, rpy = origin(c)
            geo = list(c.find("geometry"))
            assert len(geo) == 1, name
            g = geo[0]
            if g.tag == "box":
                dims = vec(g.get("size"))
            elif g.tag == "cylinder":
                dims = [float(g.get("radius")), float(g.get("length"))]
            elif g.tag == "sphere":
                dims = [float(g.get("radius"))]
            else:
                raise AssertionError("%s: collision <%s> is not a primitive" % (name, g.tag))
            collisions.append((g.tag, dims, (rpy_matrix(rpy), xyz)))
        links[name] = dict(inertial=inertial, collisions=collisions)
    joints = []
    for j in root.findall("joint"):
        xyz, rpy = origin(j)
        ax = j.find("axis")
        lim = j.find("limit")
        jt = j.get("type")
        assert jt in ("fixed", "revolute", "continuous"), (j.get("name"), jt)
        joints.append(dict(
            name=j.get("name"), type=jt, parent=j.find("parent").get("link"),
            child=j.find("child").get("link"), T=(rpy_matrix(rpy), xyz),
            axis=vec(ax.get("xyz")) if ax is not None else None,
            limit={k: float(v) for k, v in lim.attrib.items()} if lim is not None else None))
    return links, joints


class Robot:
    """The URDF as bodies: one per moving joint plus the root, each with its fixed links."""

    def __init__(self, name):
        self.name = name
        self.cfg = ROBOTS[name]
        self.urdf_rel = "models/%s/urdf/%s.urdf" % (name, name)
        self.links, joint_list = parse(os.path.join(HERE, name, "urdf", name + ".urdf"))
        self.joints = {j["name"]: j for j in joint_list}
        self.joint_list = joint_list
        children = {j["child"] for j in joint_list}
        roots = [l for l in self.links if l not in children]
        assert len(roots) == 1, roots
        self.root = roots[0]
        # The trunk body is the link the hips hang from, in its frame; it must be the root or
        # sit on it at the identity (Aliengo: base -> trunk, both the same frame).
        self.trunk_link = self.joints["FR_hip_joint"]["parent"]
        members = dict(self.members(self.root))
        T = members[self.trunk_link]
        assert is_identity(T[0]) and T[1] == [0.0, 0.0, 0.0], "trunk link off the root frame"
        # Every link in exactly one body.
        seen = []
        for body_link in self.body_links():
            seen += [l for l, _ in self.members(body_link)]
        assert sorted(seen) == sorted(self.links), "links outside the bodies"

    def body_links(self):
        return [self.root] + [self.joints["%s_%s_joint" % (leg, k)]["child"]
                              for leg in LEGS for k in ("hip", "thigh", "calf")]

    def members(self, link, T=None):
        """`link` and every link hanging from it by fixed joints, depth first in document
        order, each with its frame in `link`'s frame."""
        T = T or ([row[:] for row in IDENTITY], [0.0, 0.0, 0.0])
        out = [(link, T)]
        for j in self.joint_list:
            if j["parent"] == link and j["type"] == "fixed":
                out += self.members(j["child"], compose(T, j["T"]))
        return out

    def member_frame(self, body_link, link):
        for l, T in self.members(body_link):
            if l == link:
                return T
        raise AssertionError("%s is not on body %s" % (link, body_link))

    def inertial(self, body_link):
        """(mass, CoM, inertia about the CoM) of a body, in its frame."""
        parts = []
        for l, (R, p) in self.members(body_link):
            if self.links[l]["inertial"]:
                m, c, I = self.links[l]["inertial"]
                if not is_identity(R):
                    I = mul_mm(mul_mm(R, I), transpose(R))
                parts.append((m, add(p, mul_mv(R, c)), I))
        return lump(parts)

    def joint_frame(self, joint):
        """A moving joint's body frame in its parent body's frame (pure translation)."""
        j = self.joints[joint]
        parent_body = self.owner(j["parent"])
        T = compose(self.member_frame(parent_body, j["parent"]), j["T"])
        assert is_identity(T[0]), "%s: a rotated joint frame" % joint
        return T[1]

    def owner(self, link):
        for b in self.body_links():
            if any(l == link for l, _ in self.members(b)):
                return b
        raise AssertionError(link)

    def collisions(self, body_link, names, leg=""):
        """[(geom name, shape, dims, (R, p) in the body frame)] of the listed links."""
        out = []
        for n in names:
            link = n.format(leg=leg)
            cols = self.links[link]["collisions"]
            assert len(cols) == 1, "%s: %d collisions" % (link, len(cols))
            shape, dims, Tc = cols[0]
            T = compose(self.member_frame(body_link, link), Tc)
            out.append((link, shape, dims, T))
        return out


def lump(parts):
    """parts: list of (mass, com, I about com) in one frame -> (mass, com, I about com)."""
    m = sum(p[0] for p in parts)
    c = [sum(p[0] * p[1][k] for p in parts) / m for k in range(3)]
    I = [[0.0] * 3 for _ in range(3)]
    for mi, ci, Ii in parts:
        d = [ci[k] - c[k] for k in range(3)]
        dd = sum(x * x for x in d)
        for r in range(3):
            for s in range(3):
                I[r][s] += Ii[r][s] + mi * ((dd if r == s else 0.0) - d[r] * d[s])
    return m, c, I


# --- MJCF ------------------------------------------------------------------------------------
def f(x):
    return ("%.12g" % x).replace("e-0", "e-")


def fv(v):
    return " ".join(f(x) for x in v)


def inertial_xml(m, c, I, indent):
    return ('%s<inertial pos="%s" mass="%s" fullinertia="%s"/>\n'
            % (indent, fv(c), f(m), fv([I[0][0], I[1][1], I[2][2], I[0][1], I[0][2], I[1][2]])))


def geom_xml(name, cls, shape, dims, T, indent, rgba=None):
    R, p = T
    a = ['name="%s"' % name]
    if cls:
        a.append('class="%s"' % cls)
    a.append('type="%s"' % shape)
    if shape == "box":
        a.append('size="%s"' % fv([d / 2 for d in dims]))
    elif shape == "cylinder":
        a.append('size="%s %s"' % (f(dims[0]), f(dims[1] / 2)))
    else:
        a.append('size="%s"' % f(dims[0]))
    if rgba:
        a.append('rgba="%s"' % rgba)
    if p != [0.0, 0.0, 0.0]:
        a.append('pos="%s"' % fv(clean(p)))
    if not is_identity(R) and shape == "cylinder":
        # A cylinder is symmetric about its axis and end for end: only the axis matters,
        # written with its largest component positive.
        z = [R[0][2], R[1][2], R[2][2]]
        if max(z, key=abs) < 0.0:
            z = [-x for x in z]
        z = clean(z)
        a.append('zaxis="%s"' % fv(z))
    elif not is_identity(R) and shape == "box":
        a.append('quat="%s"' % fv(clean(quat(R))))
    return "%s<geom %s/>\n" % (indent, " ".join(a))


def check_axis(j, axis):
    assert j["axis"] == axis, "%s: axis %s, expected %s" % (j["name"], j["axis"], axis)


def write_mjcf(rb):
    cfg = rb.cfg
    col = cfg["collisions"]
    arm = cfg["armature"]
    assert arm["hip"] == arm["thigh"], "one armature for hip and thigh (RobotParams)"
    J = rb.joints
    total = sum(l["inertial"][0] for l in rb.links.values() if l["inertial"])
    out = []
    w = out.append
    w('<!-- %s for MuJoCo 2.2.2, generated by `models/gen_robot.py %s` from\n'
      '     %s (Unitree, BSD-3). Do not edit by hand: edit the generator.\n'
      '     Links on fixed joints are lumped into their parent bodies (total mass %s kg).\n'
      '     Frames: trunk body = URDF %s frame (x forward, y left, z up). Collision bits:\n'
      '     robot geoms contype 2; legs also conaffinity 4 (ball); the floor (scene.xml)\n'
      '     has conaffinity 2; ball-trunk and ball-floor contacts are explicit <pair>s. -->\n'
      % (cfg["title"], rb.name, rb.urdf_rel, f(total), rb.trunk_link))
    w('<mujoco model="%s">\n' % rb.name)
    w('  <compiler angle="radian" autolimits="true"/>\n')
    w('  <default>\n')
    w('    <default class="%s">\n' % rb.name)
    w('      <geom contype="2" conaffinity="0" condim="3" friction="0.6 0.005 0.0001"/>\n')
    w('      <joint damping="0.1" frictionloss="0.1" armature="%s"/>\n' % f(arm["hip"]))
    w('      <site group="4" rgba="1 0 0 0.3"/>\n')
    w('      <default class="leg">\n')
    w('        <geom conaffinity="4" rgba="0.25 0.25 0.25 1"/>\n')
    w('      </default>\n')
    w('      <default class="foot">\n')
    w('        <geom conaffinity="4" condim="3" solref="0.005 1" rgba="0.1 0.1 0.1 1"/>\n')
    w('      </default>\n')
    w('    </default>\n')
    w('  </default>\n')
    w('  <worldbody>\n')
    m, c, I = rb.inertial(rb.root)
    w('    <body name="trunk" pos="0 0 %s" childclass="%s">\n' % (f(TRUNK_START_HEIGHT), rb.name))
    w('      <freejoint name="root"/>\n')
    w(inertial_xml(m, c, I, "      "))
    trunk_geoms = rb.collisions(rb.root, col["trunk"])
    assert trunk_geoms[0][0] == rb.trunk_link and trunk_geoms[0][1] == "box", "trunk box first"
    for link, shape, dims, T in trunk_geoms:
        name = "trunk" if link == rb.trunk_link else link
        w(geom_xml(name, None, shape, dims, T, "      ", rgba="0.9 0.9 0.9 1"))
    imu_R, imu_p = rb.member_frame(rb.root, J["imu_joint"]["child"])
    assert is_identity(imu_R), "IMU frame rotated"
    w('      <site name="imu" pos="%s"/>\n' % fv(imu_p))
    for leg in LEGS:
        hj, tj, cj = (J["%s_%s_joint" % (leg, k)] for k in ("hip", "thigh", "calf"))
        check_axis(hj, [1.0, 0.0, 0.0])
        check_axis(tj, [0.0, 1.0, 0.0])
        check_axis(cj, [0.0, 1.0, 0.0])
        hip, thigh, calf = hj["child"], tj["child"], cj["child"]
        assert (hip, thigh, calf) == (leg + "_hip", leg + "_thigh", leg + "_calf")
        assert hj["type"] == "revolute" and cj["type"] == "revolute"
        # Hip body.
        m, c, I = rb.inertial(hip)
        w('      <body name="%s_hip" pos="%s">\n' % (leg, fv(rb.joint_frame(hj["name"]))))
        w(inertial_xml(m, c, I, "        "))
        w('        <joint name="%s_hip_joint" axis="%s" range="%s %s"/>\n'
          % (leg, fv(hj["axis"]), f(hj["limit"]["lower"]), f(hj["limit"]["upper"])))
        for link, shape, dims, T in rb.collisions(hip, col["hip"], leg):
            w(geom_xml(link, "leg", shape, dims, T, "        "))
        # Thigh body.
        m, c, I = rb.inertial(thigh)
        w('        <body name="%s_thigh" pos="%s">\n' % (leg, fv(rb.joint_frame(tj["name"]))))
        w(inertial_xml(m, c, I, "          "))
        if tj["type"] == "continuous":
            w('          <joint name="%s_thigh_joint" axis="%s"/>\n' % (leg, fv(tj["axis"])))
        else:
            w('          <joint name="%s_thigh_joint" axis="%s" range="%s %s"/>\n'
              % (leg, fv(tj["axis"]), f(tj["limit"]["lower"]), f(tj["limit"]["upper"])))
        knee = rb.joint_frame(cj["name"])
        if isinstance(col["thigh"], float):
            w('          <geom name="%s_thigh" class="leg" type="capsule" size="%s" '
              'fromto="0 0 0 %s"/>\n' % (leg, f(col["thigh"]), fv(knee)))
        else:
            for link, shape, dims, T in rb.collisions(thigh, col["thigh"], leg):
                w(geom_xml(link, "leg", shape, dims, T, "          "))
        # Calf body with the foot lumped in.
        m, c, I = rb.inertial(calf)
        w('          <body name="%s_calf" pos="%s">\n' % (leg, fv(knee)))
        w(inertial_xml(m, c, I, "            "))
        w('            <joint name="%s_calf_joint" axis="%s" range="%s %s" armature="%s"/>\n'
          % (leg, fv(cj["axis"]), f(cj["limit"]["lower"]), f(cj["limit"]["upper"]),
             f(arm["calf"])))
        (foot_link, shape, dims, T), = rb.collisions(calf, ["{leg}_foot"], leg)
        assert shape == "sphere" and is_identity(T[0])
        foot = T[1]
        if isinstance(col["calf"], float):
            # The capsule stops short of the foot sphere so only the foot touches flat ground.
            assert foot[0] == 0.0 and foot[1] == 0.0, "capsule calf needs the foot on its axis"
            w('            <geom name="%s_calf" class="leg" type="capsule" size="%s" '
              'fromto="0 0 0 0 0 %s"/>\n' % (leg, f(col["calf"]), f(foot[2] + dims[0])))
        else:
            for link, shape_c, dims_c, T_c in rb.collisions(calf, col["calf"], leg):
                w(geom_xml(link, "leg", shape_c, dims_c, T_c, "            "))
        w('            <geom name="%s_foot" class="foot" type="sphere" size="%s" pos="%s"/>\n'
          % (leg, f(dims[0]), fv(foot)))
        # Touch sensor zone: slightly larger than the foot sphere.
        w('            <site name="%s_foot" type="sphere" size="%s" pos="%s"/>\n'
          % (leg, f(dims[0] + TOUCH_MARGIN), fv(foot)))
        w('          </body>\n')
        w('        </body>\n')
        w('      </body>\n')
    w('    </body>\n')
    w('  </worldbody>\n')
    w('  <actuator>\n')
    for leg in LEGS:
        for jn in ["hip", "thigh", "calf"]:
            eff = J["%s_%s_joint" % (leg, jn)]["limit"]["effort"]
            w('    <motor name="%s_%s" joint="%s_%s_joint" ctrlrange="%s %s"/>\n'
              % (leg, jn, leg, jn, f(-eff), f(eff)))
    w('  </actuator>\n')
    w('  <sensor>\n')
    w('    <framequat name="imu_quat" objtype="site" objname="imu"/>\n')
    w('    <gyro name="imu_gyro" site="imu"/>\n')
    w('    <accelerometer name="imu_acc" site="imu"/>\n')
    w('    <framepos name="imu_pos" objtype="site" objname="imu"/>\n')
    w('    <velocimeter name="imu_vel" site="imu"/>\n')
    for leg in LEGS:
        w('    <touch name="%s_foot_touch" site="%s_foot"/>\n' % (leg, leg))
    w('  </sensor>\n')
    w('</mujoco>\n')
    return "".join(out)


SCENE = """<!-- bbq scene: the {title} ({name}.xml), a flat floor and a free tennis ball. Generated by
     `models/gen_robot.py {name}`; do not edit by hand: edit the generator.
     Loaded by src/bbq/sim (which overwrites timestep, friction, damping etc. from config) and
     viewable as is: `simulate models/{name}/scene.xml` (Debian package libmujoco-samples).
     Contact choices (DESIGN.md §6, calibrated by tests/sim/contact_calibration_test.cc):
     - elliptic friction cones with impratio 10: loaded feet do not creep inside the cone.
     - ball-trunk: explicit frictionless pair (condim 1), so the ball's tangential velocity
       relative to the trunk is kept (k_t = 1) and the normal restitution is set by solref/solimp
       alone; measured e goes into config/default.yaml (collision.restitution).
     - restitution depends on the timestep: calibrated at 0.5 ms, the shipped step. -->
<mujoco model="bbq_scene">
  <include file="{name}.xml"/>
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" cone="elliptic" impratio="10" noslip_iterations="2" gravity="0 0 -9.81"/>
  <size nconmax="200" njmax="600"/>
  <visual>
    <global offwidth="1280" offheight="720" azimuth="90" elevation="-15"/>
    <!-- No multisampling offscreen: bbq sim --video renders in software (OSMesa). -->
    <quality shadowsize="2048" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.32 0.36 0.40" rgb2="0.42 0.46 0.50"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.75 0.9" rgb2="1 1 1"
             width="256" height="256"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 -2 4" dir="0 0.4 -1" directional="true" castshadow="true"/>
    <!-- Floor: collides with robot geoms (contype 2); the ball uses the ball_floor pair. -->
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="2"
          condim="3" friction="0.6 0.005 0.0001"/>
    <!-- Target marker (moved by the harness; visual only). -->
    <site name="target" type="cylinder" size="0.05 0.001" pos="1 0 0" rgba="1 0.3 0.1 0.8"/>
    <!-- ITF tennis ball: 57 g, r = 33.5 mm, thin shell I = 2/3 m r^2. Collides with the legs by
         bitmask (contype/conaffinity 4); with trunk and floor only through the pairs below. -->
    <body name="ball" pos="0.3 0 1.8">
      <freejoint name="ball"/>
      <inertial pos="0 0 0" mass="0.057" diaginertia="4.2646e-5 4.2646e-5 4.2646e-5"/>
      <geom name="ball" type="sphere" size="0.0335" contype="4" conaffinity="4" condim="3"
            rgba="0.85 0.95 0.2 1"/>
    </body>
  </worldbody>
  <contact>
    <!-- solref (timeconst s, dampratio -), solimp (dmin, dmax, width m): see the calibration
         test. Values here are overwritten from config (sim.ball_trunk_solref ...). -->
    <pair name="ball_trunk" geom1="ball" geom2="trunk" condim="1" solref="0.03 0.075"
          solimp="0.99 0.99 0.001"/>
    <pair name="ball_floor" geom1="ball" geom2="floor" condim="3" friction="0.6 0.6 0.005 0.0001 0.0001"
          solref="0.02 0.1" solimp="0.99 0.99 0.001"/>
  </contact>
</mujoco>
"""


# --- robot.yaml --------------------------------------------------------------------------------
def same(a, b, tol=1e-12):
    return abs(a - b) <= tol


def stand_joints(l1, l2, h):
    """Leg joints (hip 0, thigh, calf) with the foot straight below the thigh joint at depth h,
    knee backward (calf < 0): as LegKinematics::StandJoints."""
    cq = (h * h - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    assert -1.0 < cq < 1.0, "depth %g out of reach" % h
    qc = -math.acos(cq)
    vx, vz = -l2 * math.sin(qc), -l1 - l2 * math.cos(qc)
    return [0.0, math.atan2(vx, -vz), qc]


def leg_parts(rb, leg, q_leg):
    """(mass, CoM, inertia) of the leg's three bodies in the trunk frame at joints q_leg."""
    out = []
    R, p = [row[:] for row in IDENTITY], [0.0, 0.0, 0.0]
    for k, q in zip(("hip", "thigh", "calf"), q_leg):
        j = rb.joints["%s_%s_joint" % (leg, k)]
        p = add(p, mul_mv(R, rb.joint_frame(j["name"])))  # joint origin in the parent body
        R = mul_mm(R, axis_angle(j["axis"], q))           # then the joint's rotation
        m, c, I = rb.inertial(j["child"])
        out.append((m, add(p, mul_mv(R, c)), mul_mm(mul_mm(R, I), transpose(R))))
    return out


def figures(rb):
    J = rb.joints
    v = {}
    v["mass"] = sum(l["inertial"][0] for l in rb.links.values() if l["inertial"])
    hips = [rb.joint_frame(leg + "_hip_joint") for leg in LEGS]
    for leg, h in zip(LEGS, hips):
        sx = 1.0 if leg[0] == "F" else -1.0
        sy = 1.0 if leg[1] == "L" else -1.0
        assert same(h[0], sx * hips[0][0]) and same(h[1], -sy * hips[0][1]), "hips asymmetric"
        assert h[2] == 0.0, "%s hip at z = %g" % (leg, h[2])
        assert sx * h[0] > 0.0 and sy * h[1] > 0.0
    v["hip_x"], v["hip_y"] = abs(hips[0][0]), abs(hips[0][1])
    thigh, calf, foot, foot_r = [], [], [], []
    for leg in LEGS:
        t = rb.joint_frame(leg + "_thigh_joint")
        c = rb.joint_frame(leg + "_calf_joint")
        (_, _, dims, _), = rb.collisions(leg + "_calf", ["{leg}_foot"], leg)
        fT = rb.member_frame(leg + "_calf", leg + "_foot")
        assert t[0] == 0.0 and t[2] == 0.0, "thigh joint off the hip's y axis"
        assert c[0] == 0.0 and c[1] == 0.0, "knee off the thigh's z axis"
        assert fT[1][0] == 0.0 and fT[1][1] == 0.0, "foot off the calf's z axis"
        thigh.append(abs(t[1]))
        calf.append(math.sqrt(sum(x * x for x in c)))
        foot.append(math.sqrt(sum(x * x for x in fT[1])))
        foot_r.append(dims[0])
    for xs in (thigh, calf, foot, foot_r):
        assert all(same(x, xs[0]) for x in xs), "legs differ: %s" % xs
    v["thigh_offset_y"], v["thigh_length"], v["calf_length"] = thigh[0], calf[0], foot[0]
    v["foot_radius"] = foot_r[0]
    (_, shape, box, (R, p)), = rb.collisions(rb.root, [rb.trunk_link])
    assert shape == "box" and is_identity(R) and p[0] == 0.0 and p[1] == 0.0, "trunk box"
    v["trunk_length"], v["trunk_width"], v["trunk_height"] = box
    v["contact_height"] = p[2] + box[2] / 2  # trunk origin to the box top
    l1, l2 = v["thigh_length"], v["calf_length"]
    q_takeoff = stand_joints(l1, l2, TAKEOFF_REACH * (l1 + l2))
    q_crouch = stand_joints(l1, l2, CROUCH_REACH * (l1 + l2))
    _, com, I = lump([rb.inertial(rb.root)] + [x for leg in LEGS
                                                for x in leg_parts(rb, leg, q_takeoff)])
    v["takeoff_com_x"], v["takeoff_com_z"] = com[0], com[2]
    v["inertia_xx"], v["inertia_yy"], v["inertia_zz"] = I[0][0], I[1][1], I[2][2]
    takeoff = (q_takeoff, com, I)
    for link in ("thigh", "calf"):
        ms = [rb.inertial(leg + "_" + link) for leg in LEGS]
        for m, c, _ in ms:
            assert same(m, ms[0][0]) and same(c[0], ms[0][1][0]) and same(c[2], ms[0][1][2]), \
                "%s links differ between legs" % link
        v[link + "_mass"], v[link + "_com_x"], v[link + "_com_z"] = \
            ms[0][0], ms[0][1][0], ms[0][1][2]
    lims = {k: [J["%s_%s_joint" % (leg, k)]["limit"] for leg in LEGS]
            for k in ("hip", "thigh", "calf")}
    for k, ls in lims.items():
        for key in ("effort", "velocity"):
            assert all(l[key] == ls[0][key] for l in ls), "%s %s differ" % (k, key)
    for key in ("effort", "velocity"):
        assert lims["hip"][0][key] == lims["thigh"][0][key], "hip and thigh %s differ" % key
    v["hip_thigh_torque_limit"] = lims["hip"][0]["effort"]
    v["calf_torque_limit"] = lims["calf"][0]["effort"]
    v["hip_thigh_speed_limit"] = lims["hip"][0]["velocity"]
    v["calf_speed_limit"] = lims["calf"][0]["velocity"]

    def joint_range(leg, k):
        j = J["%s_%s_joint" % (leg, k)]
        if j["type"] == "continuous":
            return CONTINUOUS_RANGE
        return [j["limit"]["lower"], j["limit"]["upper"]]

    for name, k, legs in (("hip_range", "hip", LEGS), ("thigh_front_range", "thigh", LEGS[:2]),
                          ("thigh_rear_range", "thigh", LEGS[2:]), ("calf_range", "calf", LEGS)):
        rs = [joint_range(leg, k) for leg in legs]
        assert all(r == rs[0] for r in rs), "%s differs between legs" % name
        v[name] = rs[0]
    for q_leg in (q_takeoff, q_crouch):
        for thigh_range in ("thigh_front_range", "thigh_rear_range"):
            for q, r in zip(q_leg, ["hip_range", thigh_range, "calf_range"]):
                assert v[r][0] <= q <= v[r][1], "pose outside %s" % r
    v["armature_hip_thigh"] = rb.cfg["armature"]["hip"]
    v["armature_calf"] = rb.cfg["armature"]["calf"]
    _, com_c, _ = lump([rb.inertial(rb.root)] + [x for leg in LEGS
                                                  for x in leg_parts(rb, leg, q_crouch)])
    v["crouch_com_x"], v["crouch_com_z"] = com_c[0], com_c[2]
    return v, takeoff, (q_crouch, com_c)


def y(x):
    if isinstance(x, list):
        return "[%s]" % ", ".join(y(e) for e in x)
    s = f(x)
    return "0" if s == "-0" else s


def write_yaml(rb, v):
    out = ["# %s: the robot's figures for the C++ side (RobotParams, src/bbq/model/params.h), a\n"
           "# config overlay. Generated by `/usr/bin/python3 models/gen_robot.py %s` from\n"
           "# %s; do not edit by hand: edit the generator.\n"
           "# Every figure from the URDF (links on fixed joints lumped, as in %s.xml) but the\n"
           "# armature (a per-robot figure of the generator). takeoff_*, inertia_*: whole robot,\n"
           "# trunk frame, legs in the take-off pose (feet straight below the hips at %g (thigh +\n"
           "# calf), hips 0, knees backward); crouch_*: the same at %g (thigh + calf). A\n"
           "# continuous joint's range is written [%s, %s].\n"
           % (rb.cfg["title"], rb.name, rb.urdf_rel, rb.name, TAKEOFF_REACH, CROUCH_REACH,
              y(CONTINUOUS_RANGE[0]), y(CONTINUOUS_RANGE[1])),
           "robot:\n"]
    assert sorted(v) == sorted(k for k, _, _ in FIELDS)
    for key, unit, rng in FIELDS:
        out.append(("  %s: %s" % (key, y(v[key]))).ljust(43) + " # %s, [%s]\n" % (unit, rng))
    out.append(bodies_yaml(rb))
    return "".join(out)


# robot.yaml `bodies`: field, unit, range as in RobotBodyParams / RobotLinkParams
# (src/bbq/model/params.h).
BODY_FIELDS = [
    ("origin", "m", "-2, 2"),
    ("axis", "-", "-1, 1"),
    ("mass", "kg", "0, 200"),
    ("com", "m", "-2, 2"),
    ("inertia", "kg m^2", "-100, 100"),
]


def bodies_yaml(rb):
    """The rigid-body tree as in NAME.xml: the trunk and, per leg, hip, thigh and calf (links
    on fixed joints lumped), each with its inertial data and (but the trunk) its joint. The
    numbers are written as the MJCF writes them (f), so both files hold the same doubles."""
    out = ["  # The rigid-body tree, the bodies of %s.xml (links on fixed joints lumped into\n"
           "  # them): the trunk (frame B) and per leg hip, thigh, calf (the foot lumped in), each\n"
           "  # child of the one before (the hip of the trunk). origin: the body's frame, its\n"
           "  # joint's centre, in the parent's frame (every frame parallel to the parent's at\n"
           "  # q = 0: the URDF's joints carry no rotation); axis: the joint's unit axis in the\n"
           "  # body frame, positive q turning the body about it; com: the CoM in the body frame;\n"
           "  # inertia: about the CoM in body axes, [xx, yy, zz, xy, xz, yz].\n" % rb.name,
           "  bodies:\n"]
    units = {k: (u, r) for k, u, r in BODY_FIELDS}

    def line(indent, key, value):
        unit, rng = units[key]
        text = "%s%s: %s" % (" " * indent, key, y(value))
        return text.ljust(43) + " # %s, [%s]\n" % (unit, rng)

    def inertial(body_link):
        m, c, I = rb.inertial(body_link)
        return [("mass", m), ("com", c),
                ("inertia", [I[0][0], I[1][1], I[2][2], I[0][1], I[0][2], I[1][2]])]

    out.append("    trunk:\n")
    for key, value in inertial(rb.root):
        out.append(line(6, key, value))
    for leg in LEGS:
        for k in ("hip", "thigh", "calf"):
            j = rb.joints["%s_%s_joint" % (leg, k)]
            out.append("    %s_%s:\n" % (leg, k))
            for key, value in [("origin", rb.joint_frame(j["name"])), ("axis", j["axis"])] + \
                    inertial(j["child"]):
                out.append(line(6, key, value))
    return "".join(out)


def main():
    if len(sys.argv) != 2 or sys.argv[1] not in ROBOTS:
        sys.exit("usage: gen_robot.py {%s}" % ",".join(ROBOTS))
    rb = Robot(sys.argv[1])
    v, (q_t, com_t, I_t), (q_c, com_c) = figures(rb)
    folder = os.path.join(HERE, rb.name)
    for fname, text in ((rb.name + ".xml", write_mjcf(rb)),
                        ("scene.xml", SCENE.format(name=rb.name, title=rb.cfg["title"])),
                        ("robot.yaml", write_yaml(rb, v))):
        with open(os.path.join(folder, fname), "w") as fh:
            fh.write(text)
    sys.stderr.write("%s: take-off joints %s, CoM %s, inertia\n  %s\n"
                     "  crouch joints %s, CoM %s\n"
                     % (rb.name, fv(q_t), fv(com_t), "\n  ".join(fv(r) for r in I_t), fv(q_c),
                        fv(com_c)))


if __name__ == "__main__":
    main()
