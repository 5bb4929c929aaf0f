#!/usr/bin/env python3
"""lfo's simulation against MuJoCo on the same scene, in one invocation.

Runs `lfo sim --joints` once to get what lfo's motors were told in every physics step and how
lfo's run ended, then `lfo bench sim --json` for lfo's speed, then MuJoCo on an equivalent
scene built here from the same files (the robot's URDF and robot.toml, the scene's scene.toml
and object URDFs): the same links, joints, masses and collision shapes, the same poses, the
same time step. MuJoCo replays lfo's commands through position and velocity actuators, so its
fingers grip the handle and the cup by friction on their own. Its outcome is judged as lfo's
is (door opened and closed, cup on the microwave floor where the task puts it, slip in the
grasp, the contact-state sequence) and printed beside lfo's.

Timing: lfo's figure is `lfo bench sim`'s (the whole run: planning, IK, stepping, contact
recording; best of --runs after a warm-up). MuJoCo's is stepping only: mj_step in a Python
loop that sets the controls, and mujoco.rollout (the same steps in C), both one thread, best
of --runs after a warm-up; the model is compiled beforehand.

    python3 benches/peers/mujoco_sim.py [--lfo target/release/lfo] [--scene scenes/microwave]
        [--task scenes/microwave/tasks/heat-cup.json] [--runs 3] [--json] [--mjcf FILE]

Needs Python 3.11 or later (tomllib) and benches/peers/requirements.txt. The scene's
equivalence, and where it differs, is in docs/robots.md ("Against MuJoCo").

Exit status: 0 when both ran (whatever the outcome checks say), 2 for bad input (a file that
is missing or unreadable, lfo failing to run), 3 when mujoco cannot be imported.
"""

import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
import tomllib
import xml.etree.ElementTree as ET

import numpy as np

SLIP_LIMIT = 0.005  # m: lfo's slip limit (src/sim/run.rs, SLIP_LIMIT)
LOST_AFTER = 0.1  # s without the fingers touching the held object: the grasp is lost
OPEN_TOLERANCE_DEG = 5.0  # how far short of the task's angle an opening may end
TARGET_TOLERANCE = 0.02  # m: the cup's final horizontal distance from the task's target


# MuJoCo's settings where they are not its defaults.
# Position actuators as stiff as lfo's arm motors want their damping integrated implicitly.
INTEGRATOR = "implicitfast"
# Friction: with MuJoCo's default pyramidal cones and impratio 1 (friction as soft as the
# normal force) the held cup creeps out of the fingers and falls at t = 22 s of heat-cup.
# Elliptic cones with friction ten times stiffer than the normal force (impratio 10, the
# option MuJoCo gives against slip) hold it.
CONE = "elliptic"
IMPRATIO = 10
# A soft equality on 50 g fingers gives way by (1 - d) / d of the grip: at the default
# impedance (0.9 to 0.95) the fingers' coupling lets the follower yield 8 mm, where lfo's
# coupling holds them together. Nearly hard:
EQUALITY_SOLIMP = "0.99 0.9999 0.001"


class BadInput(Exception):
    """A missing or unreadable input, or lfo failing to run."""


# ---------------------------------------------------------------------------------------------
# Geometry


def rpy_quat(rpy):
    """URDF roll, pitch, yaw (fixed axes X, Y, Z) as a quaternion (w, x, y, z)."""
    r, p, y = rpy
    cr, sr = math.cos(r / 2), math.sin(r / 2)
    cp, sp = math.cos(p / 2), math.sin(p / 2)
    cy, sy = math.cos(y / 2), math.sin(y / 2)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def quat_matrix(q):
    """The rotation matrix of a quaternion (w, x, y, z)."""
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def floats(text, n=3, default=0.0):
    if text is None:
        return [default] * n
    v = [float(x) for x in text.split()]
    if len(v) != n:
        raise ValueError(f"expected {n} numbers, got '{text}'")
    return v


def fmt(v):
    return " ".join(f"{x:.10g}" for x in v)


# ---------------------------------------------------------------------------------------------
# URDF


class Urdf:
    """The parts of a URDF that lfo uses: links (inertial, collisions) and joints."""

    def __init__(self, path):
        self.path = path
        try:
            self.read(ET.parse(path).getroot())
        except (OSError, ET.ParseError) as e:
            raise BadInput(f"{path}: cannot read URDF: {e}") from e
        except (ValueError, AttributeError, KeyError) as e:
            raise BadInput(f"{path}: not a URDF lfo reads: {e}") from e

    def read(self, root):
        path = self.path
        self.links = {}
        for link in root.findall("link"):
            name = link.get("name")
            inertial = None
            el = link.find("inertial")
            if el is not None:
                o = el.find("origin")
                i = el.find("inertia")
                inertial = {
                    "xyz": floats(o.get("xyz") if o is not None else None),
                    "rpy": floats(o.get("rpy") if o is not None else None),
                    "mass": float(el.find("mass").get("value")),
                    "inertia": [float(i.get(k, "0")) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")],
                }
            shapes = []
            for col in link.findall("collision"):
                o = col.find("origin")
                g = col.find("geometry")
                shape = None
                for kind in ("box", "cylinder", "capsule", "sphere", "mesh"):
                    s = g.find(kind)
                    if s is not None:
                        shape = (kind, s)
                        break
                if shape is None:
                    raise BadInput(f"{path}: link '{name}': a collision without geometry")
                if shape[0] == "mesh":
                    raise BadInput(f"{path}: link '{name}': mesh collision shapes are not supported by this peer")
                shapes.append({
                    "name": col.get("name") or name,
                    "xyz": floats(o.get("xyz") if o is not None else None),
                    "rpy": floats(o.get("rpy") if o is not None else None),
                    "kind": shape[0],
                    "attrs": dict(shape[1].attrib),
                })
            self.links[name] = {"inertial": inertial, "shapes": shapes}
        self.joints = []
        for j in root.findall("joint"):
            o = j.find("origin")
            lim = j.find("limit")
            mimic = j.find("mimic")
            self.joints.append({
                "name": j.get("name"),
                "type": j.get("type"),
                "parent": j.find("parent").get("link"),
                "child": j.find("child").get("link"),
                "xyz": floats(o.get("xyz") if o is not None else None),
                "rpy": floats(o.get("rpy") if o is not None else None),
                "axis": floats(j.find("axis").get("xyz")) if j.find("axis") is not None else [1.0, 0.0, 0.0],
                "lower": float(lim.get("lower", "0")) if lim is not None else None,
                "upper": float(lim.get("upper", "0")) if lim is not None else None,
                "mimic": None if mimic is None else (
                    mimic.get("joint"), float(mimic.get("multiplier", "1")), float(mimic.get("offset", "0"))),
            })
        children = {j["child"] for j in self.joints}
        roots = [n for n in self.links if n not in children]
        if len(roots) != 1:
            raise BadInput(f"{path}: expected one root link, found {roots}")
        self.root = roots[0]

    def joint(self, name):
        return next((j for j in self.joints if j["name"] == name), None)


def geom_element(parent, shape, name, entity, priority, friction, contype, conaffinity):
    """A MuJoCo geom for one URDF collision shape (all of URDF's primitives along z, as MuJoCo's)."""
    a = shape["attrs"]
    kind = shape["kind"]
    if kind == "box":
        size = [x / 2 for x in floats(a["size"])]
        mj = "box"
    elif kind == "cylinder":
        size = [float(a["radius"]), float(a["length"]) / 2]
        mj = "cylinder"
    elif kind == "capsule":
        size = [float(a["radius"]), float(a["length"]) / 2]
        mj = "capsule"
    else:
        size = [float(a["radius"])]
        mj = "sphere"
    ET.SubElement(parent, "geom", {
        "name": name, "type": mj, "size": fmt(size), "pos": fmt(shape["xyz"]),
        "quat": fmt(rpy_quat(shape["rpy"])), "friction": f"{friction:.10g} 0.005 0.0001",
        "priority": str(priority), "contype": str(contype), "conaffinity": str(conaffinity),
    })
    return (name, entity)


# ---------------------------------------------------------------------------------------------
# The scene


def resolve(base_dir, rel):
    return os.path.normpath(os.path.join(base_dir, rel))


def load_toml(path):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise BadInput(f"{path}: cannot read: {e}") from e


class Scene:
    """lfo's scene files as the peer reads them."""

    def __init__(self, scene_path):
        path = os.path.join(scene_path, "scene.toml") if os.path.isdir(scene_path) else scene_path
        self.dir = os.path.dirname(path)
        self.cfg = load_toml(path)
        rsec = dict(self.cfg.get("robot", {}))
        robot_dir = resolve(self.dir, rsec.pop("robot"))
        robot_file = os.path.join(robot_dir, "robot.toml") if os.path.isdir(robot_dir) else robot_dir
        robot = load_toml(robot_file)
        # The scene's [robot] keys override the robot file's.
        base = rsec.pop("base", {})
        robot.update(rsec)
        self.robot = robot
        self.base = (base.get("position", [0.0, 0.0, 0.0]), base.get("rpy", [0.0, 0.0, 0.0]))
        self.urdf = Urdf(resolve(os.path.dirname(robot_file), robot["urdf"]))
        phys = self.cfg.get("physics", {})
        self.dt = 1.0 / float(phys.get("rate_hz", 120))
        self.gravity = phys.get("gravity", [0.0, 0.0, -9.81])
        self.debounce = float(phys.get("debounce_s", 0.1))
        self.objects = self.cfg.get("objects", [])
        self.grasps = self.cfg.get("grasps", [])
        self.articulations = self.cfg.get("articulations", [])
        self.surfaces = self.cfg.get("surfaces", [])
        self.models = {}
        for o in self.objects:
            if "urdf" in o:
                self.models[o["name"]] = Urdf(resolve(self.dir, o["urdf"]))

    def finger_range(self):
        j = self.urdf.joint(self.robot["finger_joint"])
        lo = self.robot.get("finger_closed", j["lower"])
        hi = self.robot.get("finger_open", j["upper"])
        return lo, hi


def build_mjcf(scene):
    """The MJCF of the scene and, for each geom name, its lfo entity name."""
    rb = scene.robot
    pad = float(rb.get("pad_friction", 1.0))
    gripper_links = set(rb.get("gripper_links", []))
    # lfo combines frictions by their average; MuJoCo takes the geom of higher priority's
    # (or the larger of equal ones). The priorities below give each pair the grasp depends on
    # lfo's average: a pad on a grasped part, a grasped free object on its supports.
    grasped_links = {(g["object"], g.get("link")) for g in scene.grasps}
    movable = [o for o in scene.objects if not o.get("fixed", False)]
    held_mu = float(movable[0].get("friction", 0.5)) if len(movable) == 1 else None

    mj = ET.Element("mujoco", {"model": f"lfo-{scene.cfg.get('name', 'scene')}"})
    ET.SubElement(mj, "compiler", {"angle": "radian", "autolimits": "true"})
    ET.SubElement(mj, "option", {
        "timestep": f"{scene.dt:.17g}", "gravity": fmt(scene.gravity), "integrator": INTEGRATOR,
        "cone": CONE, "impratio": str(IMPRATIO)})
    world = ET.SubElement(mj, "worldbody")
    entities = []
    # Robot links collide with objects, not with each other (lfo disables self-contacts).
    robot_contype, robot_conaff = 2, 1
    obj_contype, obj_conaff = 1, 3

    def add_body(parent, model, link, pos, quat, prefix, geom_for, robot, joint=None):
        body = ET.SubElement(parent, "body", {"name": f"{prefix}{link}", "pos": fmt(pos), "quat": fmt(quat)})
        if robot:
            # lfo turns gravity off on the robot's links (gravity compensation).
            body.set("gravcomp", "1")
        info = model.links[link]
        if joint is not None:
            jt = joint["type"]
            if jt in ("revolute", "continuous", "prismatic"):
                attrs = {"name": f"{prefix}{joint['name']}", "type": "slide" if jt == "prismatic" else "hinge",
                         "axis": fmt(joint["axis"])}
                if jt != "continuous" and joint["lower"] is not None:
                    attrs["range"] = fmt([joint["lower"], joint["upper"]])
                    attrs["limited"] = "true"
                    if jt == "prismatic" and robot:
                        # The fingers' limits, as stiff as their coupling (see EQUALITY_SOLIMP).
                        attrs["solimplimit"] = EQUALITY_SOLIMP
                ET.SubElement(body, "joint", attrs)
        inertial = info["inertial"]
        if inertial is not None and inertial["mass"] > 0:
            ixx, iyy, izz, ixy, ixz, iyz = inertial["inertia"]
            i = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            r = quat_matrix(rpy_quat(inertial["rpy"]))
            i = r @ i @ r.T  # in the link's frame
            ET.SubElement(body, "inertial", {
                "pos": fmt(inertial["xyz"]), "mass": f"{inertial['mass']:.10g}",
                "fullinertia": fmt([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]])})
        for k, s in enumerate(info["shapes"]):
            entity, priority, friction, ct, ca = geom_for(link, s)
            entities.append(geom_element(body, s, f"{prefix}{link}#{k}", entity, priority, friction, ct, ca))
        for j in model.joints:
            if j["parent"] == link:
                add_body(body, model, j["child"], j["xyz"], rpy_quat(j["rpy"]), prefix, geom_for, robot, j)
        return body

    def robot_geom(link, s):
        if link in gripper_links:
            return "gripper", 0, pad, robot_contype, robot_conaff
        return "robot", 0, 0.5, robot_contype, robot_conaff

    pos, rpy = scene.base
    add_body(world, scene.urdf, scene.urdf.root, pos, rpy_quat(rpy), "robot/", robot_geom, True)

    for o in scene.objects:
        name = o["name"]
        mu = float(o.get("friction", 0.5))
        p = o.get("pose", {})
        opos, orpy = p.get("position", [0.0, 0.0, 0.0]), p.get("rpy", [0.0, 0.0, 0.0])
        fixed = bool(o.get("fixed", False))

        def object_geom(link, s, name=name, mu=mu, fixed=fixed):
            if (name, link) in grasped_links:
                # What the fingers take: a free object (1) or a part of a fixed one (3, above
                # the supports).
                return s["name"], 3 if fixed else 1, (pad + mu) / 2, obj_contype, obj_conaff
            if fixed and held_mu is not None:
                return s["name"], 2, (held_mu + mu) / 2, obj_contype, obj_conaff
            return s["name"], 0, mu, obj_contype, obj_conaff

        if name in scene.models:
            model = scene.models[name]
            parent = world
            if not fixed:
                raise BadInput(f"{name}: a free URDF object is not supported by this peer")
            add_body(parent, model, model.root, opos, rpy_quat(orpy), f"{name}/", object_geom, False)
            continue
        body = ET.SubElement(world, "body", {"name": name, "pos": fmt(opos), "quat": fmt(rpy_quat(orpy))})
        if not fixed:
            ET.SubElement(body, "freejoint", {"name": name})
        if "box" in o:
            shape = {"kind": "box", "attrs": {"size": fmt(o["box"])}}
        elif "cylinder" in o:
            shape = {"kind": "cylinder", "attrs": {"radius": str(o["cylinder"]["radius"]),
                                                   "length": str(o["cylinder"]["height"])}}
        else:
            shape = {"kind": "sphere", "attrs": {"radius": str(o.get("sphere", 0.05))}}
        shape.update({"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0], "name": name})
        entity, priority, friction, ct, ca = object_geom(None, shape)
        entities.append(geom_element(body, shape, f"{name}#0", entity, priority, friction, ct, ca))
        geom = body.find("geom")
        if "mass" in o and not fixed:
            geom.set("mass", f"{float(o['mass']):.10g}")

    # The links of one object do not touch each other (lfo disables a multibody's
    # self-contacts); MuJoCo leaves out only a body and its parent, and not even those where the
    # parent is welded to the world.
    contact = ET.SubElement(mj, "contact")
    for o in scene.objects:
        model = scene.models.get(o["name"])
        if model is None:
            continue
        links = list(model.links)
        for i, l1 in enumerate(links):
            for l2 in links[i + 1:]:
                ET.SubElement(contact, "exclude", {"body1": f"{o['name']}/{l1}", "body2": f"{o['name']}/{l2}"})

    # Hinge friction (lfo: dry friction at the articulation's joint).
    for a in scene.articulations:
        for j in world.iter("joint"):
            if j.get("name") == f"{a['object']}/{a['joint']}" and a.get("friction", 0) > 0:
                j.set("frictionloss", f"{float(a['friction']):.10g}")

    # The tool frame.
    tool = rb["tool_link"]
    tj = next((j for j in scene.urdf.joints if j["child"] == tool), None)
    if tj is None:
        raise BadInput(f"{scene.urdf.path}: tool link '{tool}' has no joint")
    for b in world.iter("body"):
        if b.get("name") == f"robot/{tool}":
            ET.SubElement(b, "site", {"name": "tool", "pos": "0 0 0"})

    # Mimic joints follow their leader (lfo couples their degrees of freedom).
    eq = ET.SubElement(mj, "equality")
    for j in scene.urdf.joints:
        if j["mimic"] is not None:
            leader, mult, off = j["mimic"]
            ET.SubElement(eq, "joint", {"joint1": f"robot/{j['name']}", "joint2": f"robot/{leader}",
                                        "polycoef": fmt([off, mult, 0, 0, 0]), "solimp": EQUALITY_SOLIMP})
    return mj, dict(entities)


def add_actuators(mj, scene, arm_joints, arm_inertia, arm_motor, finger_motor, commands):
    """Position and velocity actuators on the arm's joints (lfo's acceleration-based motors:
    gains times each joint's effective inertia) and a force-limited position actuator on the
    finger joint (lfo's force-based motor)."""
    act = ET.SubElement(mj, "actuator")
    for name, m in zip(arm_joints, arm_inertia):
        ET.SubElement(act, "position", {"name": f"q:{name}", "joint": f"robot/{name}",
                                        "kp": f"{arm_motor['stiffness'] * m:.10g}"})
    for name, m in zip(arm_joints, arm_inertia):
        ET.SubElement(act, "velocity", {"name": f"qd:{name}", "joint": f"robot/{name}",
                                        "kv": f"{arm_motor['damping'] * m:.10g}"})
    grip = max(c["finger_force"] for c in commands)
    ET.SubElement(act, "position", {
        "name": "finger", "joint": f"robot/{scene.robot['finger_joint']}", "kp": f"{finger_motor['stiffness']:.10g}",
        "kv": f"{finger_motor['damping']:.10g}", "forcerange": fmt([-grip, grip]), "forcelimited": "true"})


# ---------------------------------------------------------------------------------------------
# The commands


def controls(commands, n_arm, steps):
    """lfo's commands as one control row per time step: arm targets (linearly through a step
    that spans several time steps, as its velocity target says), arm velocity targets, finger
    target."""
    ctrl = np.zeros((steps, 2 * n_arm + 1))
    prev = np.array(commands[0]["q"])
    for c in commands:
        q = np.array(c["q"])
        qd = np.array(c["qd"])
        s, k = c["step"], c["span"]
        for i in range(k):
            if s + i >= steps:
                break
            ctrl[s + i, :n_arm] = prev + (q - prev) * (i + 1) / k
            ctrl[s + i, n_arm:2 * n_arm] = qd
            ctrl[s + i, 2 * n_arm] = c["finger"]
        prev = q
    return ctrl


# ---------------------------------------------------------------------------------------------
# Running MuJoCo


class Peer:
    """The compiled MuJoCo model of the scene, its ids, and its initial state."""

    def __init__(self, mujoco, scene, joints_doc):
        self.mujoco = mujoco
        self.scene = scene
        self.doc = joints_doc
        self.arm = joints_doc["arm_joints"]
        mj, self.entity_of = build_mjcf(scene)
        # Effective inertia of each arm joint (lfo's acceleration-based motors scale their
        # gains by it): 1 / (M^-1)_ii of the robot, median over the run's commanded postures.
        probe = mujoco.MjModel.from_xml_string(ET.tostring(mj, encoding="unicode"))
        inertia = self.effective_inertia(probe, joints_doc["commands"])
        add_actuators(mj, scene, self.arm, inertia, joints_doc["arm_motor"], joints_doc["finger_motor"],
                      joints_doc["commands"])
        self.arm_inertia = inertia
        self.xml = ET.tostring(mj, encoding="unicode")
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.geom_entity = [self.entity_of.get(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g), "?")
                            for g in range(m.ngeom)]
        self.tool = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool")
        self.steps = int(joints_doc["steps"])
        self.ctrl = controls(joints_doc["commands"], len(self.arm), self.steps)
        self.reset()
        self.initial = self.state()

    def jnt(self, m, name):
        j = self.mujoco.mj_name2id(m, self.mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise BadInput(f"MuJoCo model: no joint '{name}'")
        return j

    def effective_inertia(self, m, commands):
        mujoco = self.mujoco
        d = mujoco.MjData(m)
        dofs = [m.jnt_dofadr[self.jnt(m, f"robot/{n}")] for n in self.arm]
        robot = [i for i in range(m.nv) if mujoco.mj_id2name(
            m, mujoco.mjtObj.mjOBJ_BODY, m.dof_bodyid[i]).startswith("robot/")]
        qadr = [m.jnt_qposadr[self.jnt(m, f"robot/{n}")] for n in self.arm]
        rows = []
        full = np.zeros((m.nv, m.nv))
        for c in commands[:: max(1, len(commands) // 60)]:
            d.qpos[qadr] = c["q"]
            mujoco.mj_forward(m, d)
            mujoco.mj_fullM(m, d, full)
            sub = full[np.ix_(robot, robot)]
            inv = np.linalg.inv(sub)
            rows.append([1.0 / inv[robot.index(k), robot.index(k)] for k in dofs])
        return list(np.median(np.array(rows), axis=0))

    def reset(self):
        mujoco, m, d = self.mujoco, self.model, self.data
        mujoco.mj_resetData(m, d)
        first = self.doc["commands"][0]
        for name, q in zip(self.arm, first["q"]):
            d.qpos[m.jnt_qposadr[self.jnt(m, f"robot/{name}")]] = q
        _, open_ = self.scene.finger_range()
        for j in self.scene.urdf.joints:
            if j["name"] == self.scene.robot["finger_joint"] or (j["mimic"] and j["mimic"][0] == self.scene.robot["finger_joint"]):
                mult = j["mimic"][1] if j["mimic"] else 1.0
                d.qpos[m.jnt_qposadr[self.jnt(m, f"robot/{j['name']}")]] = open_ * mult
        d.ctrl[:] = self.ctrl[0]
        mujoco.mj_forward(m, d)

    def state(self):
        mujoco = self.mujoco
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        s = np.zeros(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, s, spec)
        return s

    def run_loop(self):
        """The whole replay with mj_step from Python (the controls set before each step)."""
        mujoco, m, d, ctrl = self.mujoco, self.model, self.data, self.ctrl
        self.reset()
        step = mujoco.mj_step
        t = time.perf_counter()
        for k in range(self.steps):
            d.ctrl[:] = ctrl[k]
            step(m, d)
        return time.perf_counter() - t

    def run_rollout(self):
        """The whole replay with mujoco.rollout (one thread)."""
        from mujoco import rollout
        self.reset()
        init = self.state()[None, :]
        ctrl = self.ctrl[None, :, :]
        out = np.zeros((1, self.steps, init.shape[1]))
        t = time.perf_counter()
        rollout.rollout(self.model, self.data, init, ctrl, state=out)
        wall = time.perf_counter() - t
        return wall, out[0, -1]

    # -- the checked run ----------------------------------------------------------------------

    def contacts(self):
        """Entity pairs in real contact (normal force above zero), sorted names 'a-b'."""
        mujoco, m, d = self.mujoco, self.model, self.data
        pairs = set()
        f = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            a, b = self.geom_entity[c.geom1], self.geom_entity[c.geom2]
            if a == b:
                continue
            mujoco.mj_contactForce(m, d, i, f)
            if f[0] <= 0.0:
                continue
            pairs.add(f"{a}-{b}" if a <= b else f"{b}-{a}")
        return sorted(pairs)

    def grasp_body(self, g):
        """The MuJoCo body a grasp of the scene takes."""
        sc = self.scene
        if g.get("link"):
            return f"{g['object']}/{g['link']}"
        return f"{g['object']}/{sc.models[g['object']].root}" if g["object"] in sc.models else g["object"]

    def body_entities(self, name):
        """The entity names of a body's geoms."""
        b = self.mujoco.mj_name2id(self.model, self.mujoco.mjtObj.mjOBJ_BODY, name)
        return {self.geom_entity[g] for g in range(self.model.ngeom) if self.model.geom_bodyid[g] == b}

    def body_pose(self, name):
        b = self.mujoco.mj_name2id(self.model, self.mujoco.mjtObj.mjOBJ_BODY, name)
        if b < 0:
            raise BadInput(f"MuJoCo model: no body '{name}'")
        return self.data.xpos[b].copy(), self.data.xmat[b].reshape(3, 3).copy()

    def run_checked(self):
        """The replay stepped one by one with the contact states, the door and every grasp
        point recorded (untimed)."""
        mujoco, m, d = self.mujoco, self.model, self.data
        sc = self.scene
        self.reset()
        arts = []
        for a in sc.articulations:
            j = self.jnt(m, f"{a['object']}/{a['joint']}")
            arts.append((a["name"], m.jnt_qposadr[j], math.radians(a.get("closed_max_deg", 5.0)),
                         math.radians(a.get("open_min_deg", 10.0))))
        grasp_bodies = [(g["name"], self.grasp_body(g), np.array(g["point"], dtype=float)) for g in sc.grasps]
        states = {n: ("closed" if d.qpos[adr] <= lo else "open") for n, adr, lo, hi in arts}
        spans = []  # [start, end, contacts, states]
        trace = []  # per time: t, door angles, tool pose, each grasp point in the tool frame, contacts

        def observe(t):
            c = self.contacts()
            for n, adr, lo, hi in arts:
                q = d.qpos[adr]
                states[n] = "closed" if q <= lo else ("open" if q >= hi else states[n])
            st = (tuple(c), tuple(sorted(states.items())))
            if spans and spans[-1][2] == st:
                spans[-1][1] = t
            else:
                if spans:
                    spans[-1][1] = t
                spans.append([t, t, st])
            tp = d.site_xpos[self.tool].copy()
            tr = d.site_xmat[self.tool].reshape(3, 3).copy()
            points = {}
            for gname, body, point in grasp_bodies:
                p, r = self.body_pose(body)
                points[gname] = tr.T @ (r @ point + p - tp)
            trace.append((t, {n: float(d.qpos[adr]) for n, adr, _, _ in arts}, tp, points, set(c)))

        observe(0.0)
        for k in range(self.steps):
            d.ctrl[:] = self.ctrl[k]
            mujoco.mj_step(m, d)
            if not np.all(np.isfinite(d.qpos)):
                raise RuntimeError(f"MuJoCo diverged at t = {d.time:.3f} s")
            observe((k + 1) * sc.dt)
        seq = []
        for s in spans:
            if s[1] - s[0] < sc.debounce:
                continue
            if seq and seq[-1][2] == s[2]:
                seq[-1][1] = s[1]
            else:
                seq.append(list(s))
        return trace, seq, self.state()


# ---------------------------------------------------------------------------------------------
# Judging MuJoCo's run as lfo's is judged


def state_text(st):
    contacts, arts = st
    return "{" + ", ".join(contacts) + "}" + "".join(f" {k}:{v}" for k, v in arts)


def lfo_state_text(s):
    return "{" + ", ".join(s["contacts"]) + "}" + "".join(f" {k}:{v}" for k, v in sorted(s["articulations"].items()))


def judge(peer, trace, seq, lfo_run, task):
    """MuJoCo's run judged as lfo judges its own: each check with MuJoCo's figure, lfo's figure
    from its own run of the same task, the limit, and whether MuJoCo's passes."""
    sc = peer.scene
    dt = sc.dt
    checks = []

    def check(name, ok, mujoco_value, lfo_value, limit, unit=""):
        checks.append({"check": name, "ok": bool(ok), "mujoco": mujoco_value, "lfo": lfo_value,
                       "limit": limit, "unit": unit})

    times = np.array([t for t, *_ in trace])

    def at(t):
        return trace[int(np.clip(np.searchsorted(times, t - 1e-9), 0, len(trace) - 1))]

    outcomes = lfo_run["outcomes"]
    steps = task["steps"]
    art_names = [a["name"] for a in sc.articulations]
    # Each opening reaches the task's angle (at the end of lfo's step).
    for o in outcomes:
        step = steps[o["index"]]
        if o["action"] != "open_by_rotate" or not art_names:
            continue
        want = math.degrees(step["joint"]["revolute"]["angle"])
        got = math.degrees(at(o["end"])[1][art_names[0]])
        m = re.search(r"at (-?[0-9.]+) degrees", o["message"])
        check(f"{art_names[0]} opened to the task's {want:.0f} degrees (end of step {o['index']}, "
              f"t = {o['end']:.2f} s)", got >= want - OPEN_TOLERANCE_DEG, round(got, 2),
              float(m.group(1)) if m else None, f">= {want - OPEN_TOLERANCE_DEG:.0f}", "degrees")
    # Closed again at the end.
    final = trace[-1]
    lfo_arts = dict((n, v) for n, v in lfo_run["final_articulations"])
    for a in sc.articulations:
        got = math.degrees(final[1][a["name"]])
        lfo = lfo_arts.get(a["name"])
        limit = a.get("closed_max_deg", 5.0)
        check(f"{a['name']} closed at the end", got <= limit, round(got, 2),
              round(math.degrees(lfo), 2) if lfo is not None else None, f"<= {limit:g}", "degrees")
    # A moved object ends on the surface it was put on, upright, where the task put it.
    moved = {}
    for s in steps:
        if s["action"] == "attach_to_plane":
            moved[s["object"]] = [s["surfaces"][0], None]
    for s in steps:
        if s["action"] == "move_object" and s["object"] in moved:
            moved[s["object"]][1] = s["target"]["position"]
    lfo_final = dict((n, p) for n, p in lfo_run["final_object_poses"])
    for obj, (surface, target) in moved.items():
        p, r = peer.body_pose(obj)
        surf = next(x for x in sc.surfaces if x["name"] == surface)
        entity = surf.get("collision", surf["object"])
        touching = any(sorted([entity, obj]) == sorted(pair.split("-")) for pair in final[4])
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, r[2, 2]))))
        lfo_rpy = lfo_final.get(obj, {}).get("rpy")
        lfo_tilt = math.degrees(math.acos(math.cos(lfo_rpy[0]) * math.cos(lfo_rpy[1]))) if lfo_rpy else None
        check(f"{obj} stands on {surface} at the end (touching it, tilt)", touching and tilt < 5.0,
              round(tilt, 2) if touching else "not touching",
              round(lfo_tilt, 2) if lfo_tilt is not None else None, "< 5", "degrees")
        if target is not None:
            dist = math.hypot(p[0] - target[0], p[1] - target[1])
            lp = lfo_final.get(obj, {}).get("position")
            lfo_d = math.hypot(lp[0] - target[0], lp[1] - target[1]) if lp else None
            check(f"{obj} where the task puts it (from its last target across)", dist <= TARGET_TOLERANCE,
                  round(dist * 1000, 1), round(lfo_d * 1000, 1) if lfo_d is not None else None,
                  f"<= {TARGET_TOLERANCE * 1000:.0f}", "mm")
    # Grasps: from each closing of the fingers to their opening, the grasp point's drift in the
    # tool frame since lfo took hold (the end of its grasp step); deeper into the grasp does not
    # count, as in lfo; and the fingers keep touching what they hold.
    lo, _ = sc.finger_range()
    commands = peer.doc["commands"]
    holds = []
    for i, c in enumerate(commands):
        closed = c["finger"] < lo
        was = i > 0 and commands[i - 1]["finger"] < lo
        if closed and not was:
            holds.append([c["step"] * dt, times[-1]])
        if was and not closed and holds:
            holds[-1][1] = c["step"] * dt
    for start, end in holds:
        grasp_step = next((o for o in outcomes
                           if o["action"] == "grasp_object" and o["start"] <= start <= o["end"]), None)
        ref_t = grasp_step["end"] if grasp_step else start + 0.3
        ref = at(ref_t)
        name = min(ref[3], key=lambda g: np.linalg.norm(ref[3][g]))
        held = peer.body_entities(peer.grasp_body(next(g for g in sc.grasps if g["name"] == name)))
        touch = {"-".join(sorted(["gripper", e])) for e in held}
        slip, last_touch, lost = 0.0, ref_t, False
        for t, _, _, points, contacts in trace:
            if t < ref_t or t >= end:
                continue
            dv = points[name] - ref[3][name]
            slip = max(slip, math.sqrt(dv[0] ** 2 + dv[1] ** 2 + max(dv[2], 0.0) ** 2))
            if touch & contacts:
                last_touch = t
            if t - last_touch > LOST_AFTER:
                lost = True
        lfo_slip = max((o["max_slip_mm"] for o in outcomes
                        if o["end"] > ref_t + 1e-6 and o["start"] < end - 1e-6), default=None)
        check(f"{name} held {ref_t:.2f}-{end:.2f} s: slip in the grasp{' (LOST)' if lost else ''}",
              slip <= SLIP_LIMIT and not lost, round(slip * 1000, 2),
              round(lfo_slip, 2) if lfo_slip is not None else None, f"<= {SLIP_LIMIT * 1000:.0f}", "mm")
    mj_seq = [state_text(s[2]) for s in seq]
    lfo_seq = [lfo_state_text(s["state"]) for s in lfo_run["contact_states"]]
    check(f"contact-state sequence, debounced as lfo's ({len(mj_seq)} states, lfo {len(lfo_seq)})",
          mj_seq == lfo_seq, mj_seq, lfo_seq, "the same")
    return checks


# ---------------------------------------------------------------------------------------------


def run_lfo(lfo, args, what):
    try:
        p = subprocess.run([lfo] + args, capture_output=True, text=True)
    except OSError as e:
        raise BadInput(f"{lfo}: cannot run: {e}") from e
    if p.returncode not in (0, 1):
        raise BadInput(f"{what} exited {p.returncode}: {p.stderr.strip()}")
    try:
        return json.loads(p.stdout)
    except json.JSONDecodeError as e:
        raise BadInput(f"{what}: output is not JSON: {e}") from e


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lfo", default="target/release/lfo", help="the lfo binary")
    ap.add_argument("--scene", default="scenes/microwave")
    ap.add_argument("--task", default="scenes/microwave/tasks/heat-cup.json")
    ap.add_argument("--runs", type=int, default=3, help="timed runs of each, after one warm-up")
    ap.add_argument("--json", action="store_true", help="print JSON")
    ap.add_argument("--mjcf", help="also write the MuJoCo model (MJCF) here")
    a = ap.parse_args()
    if a.runs < 1:
        print("mujoco_sim.py: --runs must be at least 1", file=sys.stderr)
        return 2
    try:
        import mujoco
    except ImportError as e:
        print(f"mujoco_sim.py: cannot import mujoco ({e}): pip install -r benches/peers/requirements.txt",
              file=sys.stderr)
        return 3
    try:
        return compare(mujoco, a)
    except BadInput as e:
        print(f"mujoco_sim.py: {e}", file=sys.stderr)
        return 2


def compare(mujoco, a):
    scene = Scene(a.scene)
    try:
        with open(a.task) as f:
            task = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        raise BadInput(f"{a.task}: cannot read task: {e}") from e
    with tempfile.TemporaryDirectory() as tmp:
        joints = os.path.join(tmp, "joints.json")
        lfo_run = run_lfo(a.lfo, ["sim", "--scene", a.scene, "--task", a.task, "--joints", joints, "--json"],
                          "lfo sim")
        with open(joints) as f:
            doc = json.load(f)
    bench = run_lfo(a.lfo, ["bench", "sim", "--scene", a.scene, "--task", a.task, "--runs", str(a.runs), "--json"],
                    "lfo bench sim")
    if bench["steps"] != doc["steps"]:
        raise BadInput(f"lfo bench sim took {bench['steps']} steps, lfo sim {doc['steps']}: not the same run")

    peer = Peer(mujoco, scene, doc)
    if a.mjcf:
        with open(a.mjcf, "w") as f:
            f.write(peer.xml)
    trace, seq, checked_final = peer.run_checked()
    checks = judge(peer, trace, seq, lfo_run, task)

    peer.run_loop()
    loop = min(peer.run_loop() for _ in range(a.runs))
    loop_final = peer.state()
    peer.run_rollout()
    best = None
    for _ in range(a.runs):
        wall, roll_final = peer.run_rollout()
        best = wall if best is None else min(best, wall)
    same = bool(np.array_equal(loop_final, checked_final) and np.array_equal(roll_final, checked_final))

    steps, dt = doc["steps"], doc["dt"]
    simulated = steps * dt
    lfo_rtf = bench["real_time_factor"]
    out = {
        "task": doc["task"], "scene": doc["scene"], "dt": dt, "steps": steps, "simulated_s": simulated,
        "threads": 1, "runs": a.runs,
        "lfo": {
            "wall_s": bench["wall_s"], "steps_per_s": bench["steps_per_s"], "real_time_factor": lfo_rtf,
            "physics_steps": doc["physics_steps"], "success": bench["success"],
            "times": "the whole run: planning, IK, stepping, contact recording",
        },
        "mujoco": {
            "version": mujoco.__version__,
            "mj_step": {"wall_s": loop, "steps_per_s": steps / loop, "real_time_factor": simulated / loop},
            "rollout": {"wall_s": best, "steps_per_s": steps / best, "real_time_factor": simulated / best},
            "times": "stepping only, the model compiled beforehand",
            "same_state_all_ways": same,
            "arm_effective_inertia": [round(x, 5) for x in peer.arm_inertia],
            "success": all(c["ok"] for c in checks),
            "checks": checks,
        },
        "ratio": {"mj_step": lfo_rtf / (simulated / loop), "rollout": lfo_rtf / (simulated / best)},
    }
    if a.json:
        print(json.dumps(out, indent=2))
        return 0
    mj = out["mujoco"]
    print(f"sim {out['task']} against MuJoCo {mj['version']}: {steps} steps of {dt * 1000:.3f} ms "
          f"({simulated:.1f} s simulated), 1 thread, best of {a.runs}")
    print(f"  lfo                 {bench['wall_s']:.3f} s  {bench['steps_per_s']:7.0f} steps/s  "
          f"{lfo_rtf:6.1f}x real time  (whole run, {doc['physics_steps']} physics steps for the {steps})")
    for k, label in (("mj_step", "MuJoCo mj_step"), ("rollout", "MuJoCo rollout")):
        f = mj[k]
        print(f"  {label:<19} {f['wall_s']:.3f} s  {f['steps_per_s']:7.0f} steps/s  "
              f"{f['real_time_factor']:6.1f}x real time  (stepping only)")
    print(f"  lfo/MuJoCo: {out['ratio']['mj_step']:.2f} (against mj_step), {out['ratio']['rollout']:.2f} (against rollout)")
    print(f"MuJoCo replaying lfo's commands: {'the task succeeds' if mj['success'] else 'the task FAILS'}"
          f" (lfo: {'succeeds' if bench['success'] else 'fails'})")
    for c in checks:
        mark = "ok  " if c["ok"] else "FAIL"
        if isinstance(c["mujoco"], list):
            print(f"  {mark} {c['check']}")
            if not c["ok"]:
                print("       MuJoCo: " + " -> ".join(c["mujoco"]))
                print("       lfo:    " + " -> ".join(c["lfo"]))
            continue
        print(f"  {mark} {c['check']}: MuJoCo {c['mujoco']}, lfo {c['lfo']} ({c['limit']} {c['unit']})")
    if not same:
        print("  note: the timed runs did not end in the checked run's state")
    return 0


if __name__ == "__main__":
    sys.exit(main())
