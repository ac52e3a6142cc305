#!/usr/bin/env python3
"""Writes the seated-user bodies (robots/seated_user_*.urdf) and the CPMC scenarios
(scenarios/seated/*.toml) of issue 11. Re-run after editing: `python3 scenarios/seated/generate.py`.

A seated user on a wheelchair (seat, backrest, armrests, wheels as scene objects) in front of
an RGB-D camera about 1 m away, a cluttered wall behind (a wooden door and a poster with a
face, both skin-coloured confusers inside the papers' 2 m depth band). Each subject has its own
body scale, skin albedo and clothing (its own URDF; the model name `seated_user` is shared so
every subject is the same body topology). Four activities of the CPMC papers (holding a cup,
clapping, one hand up and down occluding the other, both hands rotating forward and back),
written as reach scripts of the palm centres (inverse kinematics at load time) with finger
flexion on top. Subject s4 has a reduced motion range (60 %) with a 4 Hz wrist tremor, as the
papers' C6 quadriplegic user. Subjects t1 and t2 are the training subjects of the skin model
(never in a test suite).
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ROBOTS = os.path.join(HERE, "..", "..", "robots")

# name: (scale, skin sRGB, shirt sRGB, trousers sRGB, hair sRGB, range, tremor)
SUBJECTS = {
    "s1": (1.00, (0.87, 0.66, 0.55), (0.20, 0.30, 0.60), (0.15, 0.15, 0.20), (0.20, 0.13, 0.08), 1.0, False),
    "s2": (0.92, (0.64, 0.45, 0.34), (0.62, 0.16, 0.16), (0.25, 0.22, 0.20), (0.05, 0.05, 0.05), 1.0, False),
    "s3": (1.08, (0.80, 0.57, 0.44), (0.25, 0.45, 0.30), (0.30, 0.30, 0.35), (0.45, 0.32, 0.15), 1.0, False),
    "s4": (0.97, (0.47, 0.32, 0.23), (0.50, 0.50, 0.53), (0.12, 0.12, 0.12), (0.08, 0.06, 0.05), 0.6, True),
    "t1": (1.03, (0.83, 0.61, 0.49), (0.13, 0.13, 0.15), (0.35, 0.30, 0.25), (0.30, 0.20, 0.10), 1.0, False),
    "t2": (0.95, (0.56, 0.39, 0.29), (0.70, 0.60, 0.20), (0.20, 0.25, 0.35), (0.10, 0.08, 0.06), 1.0, False),
}
TEST = ["s1", "s2", "s3", "s4"]
TRAIN = ["t1", "t2"]
SEAT_Z = 0.50
FPS = 30.0
SECONDS = 20.0


def f(x):
    return f"{x:.4f}".rstrip("0").rstrip(".") if abs(x) > 1e-9 else "0"


def v(*xs):
    return " ".join(f(x) for x in xs)


def arr(xs):
    return "[" + ", ".join(f(x) for x in xs) + "]"


class Body:
    """Dimensions of one subject (metres, scaled by k)."""

    def __init__(self, k):
        self.k = k
        self.shoulder = (0.0, 0.20 * k, 0.58 * k)  # relative to the seat (pelvis origin)
        self.upper = 0.28 * k
        self.fore = 0.25 * k
        self.palm = 0.10 * k
        self.face_z = 0.72 * k + 0.11 * k  # head centre above the seat

    def shoulder_world(self, side):
        x, y, z = self.shoulder
        return (x, side * y, SEAT_Z + z)

    def face_world(self):
        return (0.01 * self.k, 0.0, SEAT_Z + self.face_z)


def material(name, rgb):
    return f'  <material name="{name}"><color rgba="{v(*rgb)} 1"/></material>\n'


def visual(geom, xyz=(0, 0, 0), rpy=(0, 0, 0), mat="skin"):
    return (f'    <visual><origin xyz="{v(*xyz)}" rpy="{v(*rpy)}"/><geometry>{geom}</geometry>'
            f'<material name="{mat}"/></visual>\n')


def box(sx, sy, sz):
    return f'<box size="{v(sx, sy, sz)}"/>'


def cyl(r, l):
    return f'<cylinder radius="{f(r)}" length="{f(l)}"/>'


def sphere(r):
    return f'<sphere radius="{f(r)}"/>'


def link(name, body="", keypoints=()):
    kps = "".join(f'    <keypoint name="{n}" xyz="{v(*p)}"/>\n' for n, p in keypoints)
    return f'  <link name="{name}">\n{body}{kps}  </link>\n'


def joint(name, kind, parent, child, xyz=(0, 0, 0), axis=(0, 0, 1), lim=None):
    s = f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
    s += f'<origin xyz="{v(*xyz)}" rpy="0 0 0"/>'
    if kind != "fixed":
        s += f'<axis xyz="{v(*axis)}"/>'
        lo, hi = lim
        s += f'<limit lower="{f(math.radians(lo))}" upper="{f(math.radians(hi))}" effort="10" velocity="5"/>'
    return s + "</joint>\n"


def arm(side_name, s, b):
    """One arm: shoulder (flexion, abduction, rotation), elbow, wrist (flexion, deviation),
    palm, fingers and thumb. `s` = +1 for the left arm (world +y), -1 for the right."""
    k = b.k
    p = side_name
    out = ""
    out += link(f"{p}_shoulder_a") + link(f"{p}_shoulder_b")
    out += link(f"{p}_upper_arm", visual(cyl(0.045 * k, b.upper), (0, 0, -b.upper / 2), mat="shirt")
                + visual(sphere(0.05 * k), mat="shirt"),
                [(f"{p}_shoulder", (0, 0, 0))])
    out += link(f"{p}_forearm", visual(cyl(0.036 * k, b.fore - 0.02 * k), (0, 0, -(b.fore - 0.02 * k) / 2 - 0.005 * k), mat="shirt")
                + visual(sphere(0.04 * k), mat="shirt"),
                [(f"{p}_elbow", (0, 0, 0))])
    out += link(f"{p}_wrist_a")
    out += link(f"{p}_palm", visual(box(0.075 * k, 0.03 * k, b.palm), (0, 0, -b.palm / 2)),
                [(f"{p}_wrist", (0, 0, 0)), (f"{p}_hand_centre", (0, 0, -b.palm / 2))])
    out += link(f"{p}_fingers", visual(box(0.072 * k, 0.022 * k, 0.075 * k), (0, 0, -0.0375 * k)),
                [(f"{p}_fingertips", (0, 0, -0.075 * k))])
    out += link(f"{p}_thumb", visual(cyl(0.011 * k, 0.05 * k), (0, 0, -0.025 * k)))
    sh = b.shoulder
    out += joint(f"{p}_shoulder_flex", "revolute", "torso", f"{p}_shoulder_a", (sh[0], s * sh[1], sh[2] - 0.12 * k), (0, -1, 0), (-40, 120))
    out += joint(f"{p}_shoulder_abd", "revolute", f"{p}_shoulder_a", f"{p}_shoulder_b", axis=(s, 0, 0), lim=(-30, 90))
    out += joint(f"{p}_shoulder_rot", "revolute", f"{p}_shoulder_b", f"{p}_upper_arm", axis=(0, 0, s), lim=(-80, 80))
    out += joint(f"{p}_elbow", "revolute", f"{p}_upper_arm", f"{p}_forearm", (0, 0, -b.upper), (0, -1, 0), (0, 145))
    out += joint(f"{p}_wrist_flex", "revolute", f"{p}_forearm", f"{p}_wrist_a", (0, 0, -b.fore), (0, 0, 1), (-70, 70))
    out += joint(f"{p}_wrist_dev", "revolute", f"{p}_wrist_a", f"{p}_palm", axis=(1, 0, 0), lim=(-30, 30))
    out += joint(f"{p}_finger_flex", "revolute", f"{p}_palm", f"{p}_fingers", (0, 0, -b.palm), (-s, 0, 0), (0, 95))
    out += joint(f"{p}_thumb_flex", "revolute", f"{p}_palm", f"{p}_thumb", (0.03 * k, -s * 0.01 * k, -0.03 * k), (0, 0, 1), (-10, 60))
    return out


def urdf(name):
    k, skin, shirt, trousers, hair, _, _ = SUBJECTS[name]
    b = Body(k)
    out = '<?xml version="1.0"?>\n'
    out += (f"<!-- Seated user {name} of the CPMC scenes (issue 11), written by scenarios/seated/generate.py:\n"
            f"     body scale {k}, skin {skin}, shirt {shirt}. Fixed base at the seat (pelvis origin), facing +x.\n"
            "     Arms: shoulder flexion / abduction / rotation, elbow, wrist flexion / deviation, fingers\n"
            "     and thumb (the left arm mirrors the right). Primitive geometry of realistic size. -->\n")
    out += '<robot name="seated_user">\n'
    out += material("skin", skin) + material("shirt", shirt) + material("trousers", trousers)
    out += material("hair", hair) + material("features", (0.12, 0.07, 0.06))
    legs = (visual(box(0.22 * k, 0.32 * k, 0.12 * k), (0, 0, 0.06 * k), mat="trousers")
            + "".join(visual(box(0.40 * k, 0.13 * k, 0.12 * k), (0.24 * k, y * k, 0.06 * k), mat="trousers") for y in (0.085, -0.085))
            + "".join(visual(box(0.11 * k, 0.11 * k, 0.40 * k), (0.42 * k, y * k, -0.20 * k), mat="trousers") for y in (0.085, -0.085)))
    out += link("pelvis", legs)
    out += link("torso", visual(box(0.20 * k, 0.36 * k, 0.48 * k), (0, 0, 0.36 * k), mat="shirt"),
                [("chest", (0.10 * k, 0, 0.45 * k))])
    out += joint("torso_fix", "fixed", "pelvis", "torso")
    out += link("neck", visual(cyl(0.05 * k, 0.14 * k), (0, 0, 0.07 * k)))
    out += joint("neck_fix", "fixed", "torso", "neck", (0, 0, 0.58 * k))
    face = [visual(sphere(0.095 * k), (0.01 * k, 0, 0.11 * k))]
    for y in (0.03, -0.03):
        face.append(visual(sphere(0.012 * k), (0.095 * k, y * k, 0.125 * k), mat="features"))
    face.append(visual(box(0.01 * k, 0.04 * k, 0.01 * k), (0.10 * k, 0, 0.07 * k), mat="features"))
    out += link("head", "".join(face), [("face_centre", (0.10 * k, 0, 0.11 * k))])
    out += joint("neck_yaw", "revolute", "neck", "head", (0, 0, 0.14 * k), (0, 0, 1), (-40, 40))
    out += link("hair", visual(sphere(0.10 * k), (-0.035 * k, 0, 0.15 * k), mat="hair"))
    out += joint("hair_fix", "fixed", "head", "hair")
    out += arm("left", 1, b) + arm("right", -1, b)
    return out + "</robot>\n"


# ---------------------------------------------------------------- scenarios

REST = {"shoulder_flex": 12, "shoulder_abd": 12, "shoulder_rot": 0, "elbow": 88, "wrist_flex": 0,
        "wrist_dev": 0, "finger_flex": 25, "thumb_flex": 10}


class Script:
    def __init__(self, body, rng, tremor):
        self.b = body
        self.items = []
        self.rng = rng
        self.tremor = tremor

    def reach(self, side, t, dur, xyz):
        p = "left" if side > 0 else "right"
        joints = [f"{p}_shoulder_flex", f"{p}_shoulder_abd", f"{p}_shoulder_rot", f"{p}_elbow"]
        self.items.append((t, "\n".join([
            "[[motion.script]]", 'type = "reach"', f'link = "{p}_palm"',
            f"point = {arr((0, 0, -self.b.palm / 2))}", f"target_xyz = {arr(xyz)}",
            f"joints = [{', '.join(chr(34) + j + chr(34) for j in joints)}]",
            f"start_s = {f(t)}", f"duration_s = {f(dur)}"])))

    def fingers(self, side, t, dur, target, cycles=None, profile=None):
        p = "left" if side > 0 else "right"
        lines = ["[[motion.script]]", 'type = "finger_flexion"',
                 f'joints = ["{p}_finger_flex", "{p}_thumb_flex"]', f"target = {arr(target)}",
                 f"start_s = {f(t)}", f"duration_s = {f(dur)}"]
        if profile:
            lines.append(f'profile = "{profile}"')
        if cycles:
            lines.append(f"cycles = {cycles}")
        self.items.append((t, "\n".join(lines)))

    def wrist_tremor(self, side, seconds):
        p = "left" if side > 0 else "right"
        self.items.append((seconds + 1, "\n".join([
            "[[motion.script]]", 'type = "finger_flexion"',
            f'joints = ["{p}_wrist_flex", "{p}_wrist_dev"]', "target = [7, 4]",
            "start_s = 0", f"duration_s = {f(seconds)}", f"cycles = {int(seconds * 4)}"])))

    def text(self):
        # reach scripts layer in file order; keep them in time order
        return "\n\n".join(s for _, s in sorted(self.items, key=lambda x: x[0]))


def lerp(a, b, w):
    return tuple(x + (y - x) * w for x, y in zip(a, b))


def activity_cup(sc, b, rng_range):
    """The right hand lifts a cup to the mouth and back (face-hand interactions)."""
    k = b.k
    face = b.face_world()
    rest = (0.30 * k, -0.24 * k, SEAT_Z + 0.30 * k)
    mouth = (face[0] + 0.17 * k, -0.05 * k, face[2] - 0.07 * k)
    goal = lerp(rest, mouth, rng_range)
    t = 0.5
    sc.fingers(-1, 0.0, 0.8, [70, 40], profile="ramp")
    while t + 4.0 <= SECONDS:
        sc.reach(-1, t, 1.4, goal)
        sc.reach(-1, t + 2.4, 1.4, rest)
        t += 4.5


def activity_clap(sc, b, rng_range):
    """Both hands meet in front of the chest about once a second."""
    k = b.k
    cz = SEAT_Z + 0.42 * k
    t = 0.4
    for side in (1, -1):
        sc.fingers(side, 0.0, 0.6, [5, 5], profile="ramp")
    while t + 1.0 <= SECONDS:
        for side in (1, -1):
            closed = (0.36 * k, side * 0.026 * k, cz)
            open_ = (0.33 * k, side * 0.17 * k, cz - 0.02 * k)
            sc.reach(side, t, 0.45, lerp(open_, closed, rng_range) if rng_range < 1 else closed)
            sc.reach(side, t + 0.5, 0.45, open_)
        t += 1.05


def activity_updown(sc, b, rng_range):
    """The left hand rests in front of the chest; the right hand moves up and down in front of
    it (nearer the camera), hiding it at the crossings."""
    k = b.k
    cz = SEAT_Z + 0.40 * k
    sc.reach(1, 0.0, 0.8, (0.30 * k, 0.04 * k, cz))
    low = (0.43 * k, 0.0, cz - 0.16 * k * rng_range)
    high = (0.43 * k, 0.0, cz + 0.16 * k * rng_range)
    t = 0.8
    sc.reach(-1, 0.0, 0.8, low)
    while t + 2.0 <= SECONDS:
        sc.reach(-1, t, 0.9, high)
        sc.reach(-1, t + 1.0, 0.9, low)
        t += 2.0


def activity_rotate(sc, b, rng_range):
    """Both hands circle in the sagittal plane, forward for half the time, then backward."""
    k = b.k
    cz = SEAT_Z + 0.38 * k
    r = 0.09 * k * rng_range
    steps = 8
    seg = 0.25
    t = 0.6
    for side in (1, -1):
        sc.reach(side, 0.0, 0.6, (0.34 * k + r, side * 0.10 * k, cz))
    n = 0
    while t + seg <= SECONDS:
        direction = 1 if t < SECONDS / 2 else -1
        n += direction
        a = 2 * math.pi * n / steps
        for side in (1, -1):
            sc.reach(side, t, seg, (0.34 * k + r * math.cos(a), side * 0.10 * k, cz + r * math.sin(a)))
        t += seg


ACTIVITIES = {"cup": activity_cup, "clap": activity_clap, "updown": activity_updown,
              "rotate": activity_rotate}
DESCRIPTIONS = {"cup": "holds a cup to the mouth and back (right hand)",
                "clap": "claps about once a second",
                "updown": "moves the right hand up and down in front of the resting left hand",
                "rotate": "rotates both hands forward, then backward"}
LIGHTS = [((-0.5, 0.2, -1.0), 0.85, 0.25), ((-0.6, -0.7, -0.6), 0.9, 0.22),
          ((-0.4, 0.8, -0.5), 0.8, 0.28), ((-1.0, 0.0, -0.4), 0.75, 0.3)]


def objects(b):
    k = b.k
    parts = []

    def obj(name, size, xyz, colour, role="distractor", texture=None):
        s = (f'[[object]]\nname = "{name}"\nrole = "{role}"\nshape = {{ type = "box", size = {arr(size)} }}\n'
             f"pose = {{ xyz = {arr(xyz)} }}\ncolour_srgb = {arr(colour)}")
        if texture:
            s += f"\ntexture = {texture}"
        parts.append(s)

    grey = (0.18, 0.18, 0.2)
    obj("seat", (0.46, 0.50, 0.06), (0.18, 0, SEAT_Z - 0.03), grey)
    obj("backrest", (0.04, 0.46, 0.50), (-0.14 * k, 0, SEAT_Z + 0.30), grey)
    arm_z = SEAT_Z + 0.58 * k - 0.12 * k - 0.28 * k - 0.036 * k - 0.03
    for side, name in ((1, "left_armrest"), (-1, "right_armrest")):
        obj(name, (0.40, 0.07, 0.04), (0.12, side * 0.285 * k, arm_z - 0.02), (0.1, 0.1, 0.1))
        parts.append(f'[[object]]\nname = "{name[:-8]}wheel"\nrole = "distractor"\n'
                     f'shape = {{ type = "cylinder", radius = 0.30, length = 0.04 }}\n'
                     f"pose = {{ xyz = {arr((0.0, side * (0.285 * k + 0.09), 0.30))}, rpy = [90, 0, 0] }}\n"
                     f"colour_srgb = [0.08, 0.08, 0.09]")
    obj("wall", (0.05, 4.0, 2.6), (-1.35, 0, 1.3), (0.62, 0.63, 0.60), texture=
        '{ type = "noise", colours_srgb = [[0.55, 0.56, 0.53], [0.70, 0.70, 0.66]], cell_m = 0.2 }')
    obj("door", (0.05, 0.85, 2.0), (-0.75, 0.80, 1.0), (0.75, 0.50, 0.32), texture='{ type = "wood", cell_m = 0.04 }')
    obj("poster", (0.02, 0.45, 0.60), (-0.74, -0.78, 1.30), (0.85, 0.85, 0.80))
    parts.append('[[object]]\nname = "poster_face"\nrole = "distractor"\n'
                 'shape = { type = "cylinder", radius = 0.10, length = 0.01 }\n'
                 "pose = { xyz = [-0.728, -0.78, 1.36], rpy = [0, 90, 0] }\ncolour_srgb = [0.86, 0.62, 0.50]")
    obj("shelf", (0.30, 0.60, 0.90), (-0.9, -1.35, 0.45), (0.55, 0.35, 0.20), texture='{ type = "wood", cell_m = 0.05 }')
    return "\n\n".join(parts)


def scenario(subject, activity, index):
    k, _, _, _, _, rng_range, tremor = SUBJECTS[subject]
    b = Body(k)
    sc = Script(b, None, tremor)
    ACTIVITIES[activity](sc, b, rng_range)
    if tremor:
        for side in (1, -1):
            sc.wrist_tremor(side, SECONDS)
    light, intensity, ambient = LIGHTS[index % len(LIGHTS)]
    name = f"seated_{subject}_{activity}"
    rest = ", ".join(f"{p}_{j} = {val}" for p in ("left", "right") for j, val in REST.items())
    face = b.face_world()
    pairs = [("right_palm", "left_palm"), ("right_fingers", "left_fingers"), ("right_palm", "left_fingers"),
             ("left_palm", "right_fingers"), ("right_thumb", "left_thumb"), ("right_thumb", "left_palm"),
             ("left_thumb", "right_palm"), ("right_thumb", "left_fingers"), ("left_thumb", "right_fingers")]
    for p in ("left", "right"):
        for l in ("forearm", "palm", "fingers", "thumb", "upper_arm"):
            pairs += [(f"{p}_{l}", "torso"), (f"{p}_{l}", "pelvis"), (f"{p}_{l}", f"{p}_armrest")]
        for l in ("palm", "fingers", "thumb"):
            pairs += [(f"{p}_{l}", "head"), (f"{p}_{l}", "neck"), (f"{p}_{l}", "hair")]
        pairs += [(f"{p}_upper_arm", "backrest"), (f"{p}_forearm", f"{'right' if p == 'left' else 'left'}_forearm")]
        for a in ("forearm", "palm", "fingers", "thumb"):
            for c in ("forearm", "palm", "fingers", "thumb"):
                pairs.append((f"{p}_{a}", f"{'right' if p == 'left' else 'left'}_{c}"))
    pairs += [("pelvis", "seat"), ("pelvis", "backrest"), ("torso", "backrest"), ("pelvis", "floor"),
              ("hair", "backrest")]
    uniq = []
    for a, c in pairs:
        if (a, c) not in uniq and (c, a) not in uniq:
            uniq.append((a, c))
    allowed = ",\n  ".join(f'["{a}", "{c}"]' for a, c in uniq)
    text = f"""# CPMC seated-user scene (issue 11), written by scenarios/seated/generate.py: subject
# {subject} {DESCRIPTIONS[activity]}; wheelchair, wooden door and a poster with a face behind.
name = "{name}"
description = "seated user {subject} {DESCRIPTIONS[activity]}; RGB-D camera at 1 m"
frames = {int(SECONDS * FPS)}
frame_rate_hz = {f(FPS)}
seed = {11 + index}

[body]
model = "seated_user_{subject}.urdf"
base = {{ xyz = [0, 0, {f(SEAT_Z)}] }}

[targets]
min_visible_px = 40

[targets.face]
links = ["head"]
keypoint = "face_centre"

[targets.left_hand]
links = ["left_palm", "left_fingers", "left_thumb"]
keypoint = "left_hand_centre"

[targets.right_hand]
links = ["right_palm", "right_fingers", "right_thumb"]
keypoint = "right_hand_centre"

[motion]
interpolation = "minimum_jerk"

[[motion.keyframe]]
t_s = 0.0
state = {{ {rest} }}

{sc.text()}

{objects(b)}

[floor]
z = 0.0
colour_srgb = [0.35, 0.33, 0.30]
texture = {{ type = "noise", colours_srgb = [[0.30, 0.28, 0.26], [0.42, 0.40, 0.36]], cell_m = 0.1 }}

[background]
colour_srgb = [0.40, 0.41, 0.43]

[[light]]
direction = {arr(light)}
intensity = {f(intensity)}

[ambient]
intensity = {f(ambient)}

[[camera]]
name = "kinect"
resolution = [640, 480]
horizontal_fov = 58
look_at = {{ eye = [1.2, 0.0, {f(SEAT_Z + 0.47 * k)}], target = [0.0, 0.0, {f(SEAT_Z + 0.47 * k)}] }}
depth = {{ model = "kinect_v1" }}
colour = {{ noise_sigma = 2.0 }}

[plausibility]
tolerance_mm = 2.0
allowed_contacts = [
  {allowed}
]
"""
    return name, text


def main():
    for s in SUBJECTS:
        with open(os.path.join(ROBOTS, f"seated_user_{s}.urdf"), "w") as fh:
            fh.write(urdf(s))
    names = {}
    for i, s in enumerate(SUBJECTS):
        for j, a in enumerate(ACTIVITIES):
            name, text = scenario(s, a, i + j)
            with open(os.path.join(HERE, name + ".toml"), "w") as fh:
                fh.write(text)
            names[(s, a)] = name
    print("wrote", len(SUBJECTS), "bodies and", len(names), "scenarios")


if __name__ == "__main__":
    main()
