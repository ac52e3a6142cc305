#!/usr/bin/env python3
"""Writes the bad-input corpus: one folder per input format, each file a malformed or
out-of-range input. The message each must produce is in the folder's expected.toml (written by
hand, not by this script). Run from the repository root: python3 tests/bad-inputs/make_corpus.py
"""
import json, os, struct, zlib

ROOT = os.path.dirname(os.path.abspath(__file__))

def put(folder, name, data):
    path = os.path.join(ROOT, folder, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    mode = 'wb' if isinstance(data, bytes) else 'w'
    with open(path, mode) as f:
        f.write(data)

SCENARIO = '''name = "corpus"
description = "a small valid scenario the corpus mutates"
frames = 4
frame_rate_hz = 30.0
seed = 1

[body]
model = "mouse_hand.dh.toml"
base = { xyz = [0.0, 0.0, 0.0] }

[motion]
interpolation = "minimum_jerk"

[[motion.keyframe]]
t_s = 0.0
state = { base_x = 0.0, base_y = 0.0, base_yaw = 0 }

[table]
top_z = 0.0
size = [0.9, 0.7]

[[light]]
direction = [0.4, 0.3, -1.0]
intensity = 0.85

[ambient]
intensity = 0.2

[[camera]]
name = "table"
resolution = [640, 480]
horizontal_fov = 45
look_at = { eye = [-0.30, -0.26, 0.38], target = [0.06, 0.0, 0.0] }
'''

def scenario(old, new):
    assert old in SCENARIO, old
    return SCENARIO.replace(old, new, 1)

def scenarios():
    put('scenario', 'valid.toml', SCENARIO)
    cases = {
        'billion-frames.toml': scenario('frames = 4', 'frames = 1000000000'),
        'huge-camera.toml': scenario('resolution = [640, 480]', 'resolution = [100000, 100000]'),
        'zero-frames.toml': scenario('frames = 4', 'frames = 0'),
        'negative-rate.toml': scenario('frame_rate_hz = 30.0', 'frame_rate_hz = -30.0'),
        'nan-rate.toml': scenario('frame_rate_hz = 30.0', 'frame_rate_hz = nan'),
        'fov-180.toml': scenario('horizontal_fov = 45', 'horizontal_fov = 180'),
        'eye-at-target.toml': scenario('eye = [-0.30, -0.26, 0.38]', 'eye = [0.06, 0.0, 0.0]'),
        'unknown-field.toml': scenario('seed = 1', 'seed = 1\ncolour_depth = 10'),
        'unknown-joint.toml': scenario('base_yaw = 0 }', 'base_yaw = 0, wrist_twist = 3 }'),
        'missing-model.toml': scenario('model = "mouse_hand.dh.toml"', 'model = "no_such_hand.dh.toml"'),
        'light-zero-direction.toml': scenario('direction = [0.4, 0.3, -1.0]', 'direction = [0.0, 0.0, 0.0]'),
        'negative-intensity.toml': scenario('intensity = 0.85', 'intensity = -1.0'),
        'not-toml.toml': SCENARIO[:120] + '\n[[camera\n',
        'string-frames.toml': scenario('frames = 4', 'frames = "four"'),
        'keyframe-nan.toml': scenario('t_s = 0.0', 't_s = nan'),
    }
    for name, text in cases.items():
        put('scenario', name, text)

SUITE = '''name = "corpus"

[[scenario]]
path = "../../../scenarios/mouse_hand_3d_mouse.toml"
'''

def suites():
    put('suite', 'valid.toml', SUITE)
    cases = {
        'scenario-invalid.toml': SUITE.replace('../../../scenarios/mouse_hand_3d_mouse.toml', '../scenario/fov-180.toml'),
        'no-scenarios.toml': 'name = "empty"\n',
        'missing-scenario.toml': SUITE.replace('mouse_hand_3d_mouse', 'no_such_scenario'),
        'unknown-field.toml': SUITE + 'threads = 3\n',
        'scenario-twice.toml': SUITE + SUITE.split('\n', 2)[2],
        'bad-toml.toml': 'name = "x\n',
        'path-number.toml': 'name = "x"\n[[scenario]]\npath = 3\n',
        'runner-divergence-negative.toml': SUITE + '[runner]\ndivergence_m = -1.0\n',
        'runner-divergence-nan.toml': SUITE + '[runner]\ndivergence_m = nan\n',
        'empty-file.toml': '',
        'binary.toml': '\x00\x01\x02 not a suite',
    }
    for name, text in cases.items():
        put('suite', name, text)

URDF = '''<?xml version="1.0"?>
<robot name="corpus">
  <link name="base"/>
  <link name="arm"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
'''

def urdfs():
    put('urdf', 'valid.urdf', URDF)
    chain = ['<?xml version="1.0"?>\n<robot name="huge">\n']
    n = 12000
    chain += [f'<link name="l{i}"/>\n' for i in range(n)]
    chain += [f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i+1}"/></joint>\n' for i in range(n - 1)]
    chain.append('</robot>\n')
    cases = {
        'too-many-links.urdf': ''.join(chain),
        'not-xml.urdf': '<robot name="x"><link name="a">',
        'wrong-root.urdf': '<?xml version="1.0"?>\n<model name="x"/>\n',
        'xacro.urdf': URDF.replace('<link name="arm"/>', '<xacro:macro name="m"/>\n  <link name="arm"/>').replace('<robot name="corpus">', '<robot name="corpus" xmlns:xacro="http://www.ros.org/wiki/xacro">'),
        'xacro-expression.urdf': URDF.replace('0 0 0.1', '0 0 ${length}'),
        'unknown-parent.urdf': URDF.replace('<parent link="base"/>', '<parent link="nowhere"/>'),
        'nan-origin.urdf': URDF.replace('0 0 0.1', '0 0 nan'),
        'zero-axis.urdf': URDF.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'),
        'inverted-limits.urdf': URDF.replace('lower="-1" upper="1"', 'lower="1" upper="-1"'),
        'loop.urdf': URDF.replace('</robot>', '''  <joint name="j2" type="fixed">
    <parent link="arm"/>
    <child link="base"/>
  </joint>
</robot>'''),
        'unknown-joint-type.urdf': URDF.replace('type="revolute"', 'type="hinge"'),
        'missing-mesh.urdf': URDF.replace('<link name="arm"/>', '<link name="arm"><visual><geometry><mesh filename="meshes/none.stl"/></geometry></visual></link>'),
        'escaping-mesh.urdf': URDF.replace('<link name="arm"/>', '<link name="arm"><visual><geometry><mesh filename="../../../../etc/passwd.stl"/></geometry></visual></link>'),
    }
    for name, text in cases.items():
        put('urdf', name, text)

DH = '''name = "corpus"
convention = "standard"
length_unit = "mm"
angle_unit = "deg"

[base]
type = "fixed"
link = "palm"

[[link]]
name = "palm"
shape = [{ type = "box", size = [95, 84, 26], xyz = [0, 0, 13] }]

[[joint]]
name = "j1"
parent = "palm"
child = "finger"
origin = { xyz = [47.5, 31.5, 10], rpy = [90, 0, 0] }
a = 45
limits = [0, 70]
'''

def dh(old, new):
    assert old in DH, old
    return DH.replace(old, new, 1)

def dhs():
    put('dh', 'valid.dh.toml', DH)
    chain = DH + ''.join(
        f'\n[[joint]]\nname = "k{i}"\nparent = "{"finger" if i == 0 else f"f{i - 1}"}"\nchild = "f{i}"\na = 1\nlimits = [0, 1]\n'
        for i in range(10001))
    cases = {
        'too-many-links.dh.toml': chain,
        'bad-toml.dh.toml': 'name = "x\n',
        'unknown-convention.dh.toml': dh('"standard"', '"sideways"'),
        'unknown-unit.dh.toml': dh('length_unit = "mm"', 'length_unit = "furlong"'),
        'nan-length.dh.toml': dh('a = 45', 'a = nan'),
        'inverted-limits.dh.toml': dh('[0, 70]', '[70, 0]'),
        'unknown-field.dh.toml': dh('a = 45', 'a = 45\ntwist = 3'),
        'unknown-parent.dh.toml': dh('parent = "palm"', 'parent = "wrist"'),
        'unknown-base.dh.toml': dh('type = "fixed"', 'type = "hovering"'),
        'duplicate-joint.dh.toml': DH + DH[DH.index('[[joint]]'):],
        'string-length.dh.toml': dh('a = 45', 'a = "ten cm"'),
        'zero-box.dh.toml': dh('size = [95, 84, 26]', 'size = [0, 84, 26]'),
    }
    for name, text in cases.items():
        put('dh', name, text)

def estimates():
    frame = {'frame': 0, 'state': None, 'lost': True}
    base = {'format': 'artrack-estimates/1', 'tracker': 'corpus', 'frames': [frame]}
    def with_frame(**fields):
        f = dict(frame, **fields)
        return json.dumps(dict(base, frames=[f]), indent=1)
    box = {'label': 'left_hand', 'centre_px': [320, 240], 'bbox_px': [300, 220, 340, 260], 'position_m': None}
    put('estimates', 'valid.json', json.dumps(base, indent=1))
    cases = {
        'confidence-7.json': with_frame(confidence=7),
        'negative-ms.json': with_frame(ms=-3.5),
        'inverted-bbox.json': with_frame(targets=[dict(box, bbox_px=[340, 220, 300, 260])]),
        'nan.json': with_frame(confidence=0.5).replace('0.5', 'NaN'),
        'infinity-ms.json': with_frame(ms=1.0).replace('"ms": 1.0', '"ms": Infinity'),
        'unknown-label.json': with_frame(targets=[dict(box, label='tail')]),
        'wrong-format.json': json.dumps(dict(base, format='artrack-estimates/0')),
        'frame-beyond.json': with_frame(frame=99),
        'frame-twice.json': json.dumps(dict(base, frames=[frame, frame])),
        'short-state.json': with_frame(state=[0.0, 0.0], lost=False),
        'unknown-parameter.json': with_frame(state={'wrist_twist': 1.0}, lost=False),
        'unknown-field.json': with_frame(colour='red'),
        'empty-tracker.json': json.dumps(dict(base, tracker=' ')),
        'truncated.json': json.dumps(base)[:40],
    }
    for name, text in cases.items():
        put('estimates', name, text)

def results():
    base = {'schema_version': 2, 'suite': 'corpus', 'runs': []}
    cases = {
        'future-schema.json': json.dumps(dict(base, schema_version=99)),
        'no-schema.json': json.dumps({'suite': 'x', 'runs': []}),
        'nan.json': '{"schema_version": NaN, "suite": "x", "runs": []}',
        'truncated.json': json.dumps(base)[:20],
        'runs-not-list.json': json.dumps(dict(base, runs={})),
        'empty.json': '',
        'array.json': '[]',
        'schema-string.json': json.dumps(dict(base, schema_version='2')),
        'binary.json': '\x00\x01',
        'run-without-fields.json': json.dumps(dict(base, runs=[{'scenario': 'x'}])),
        'infinity.json': '{"schema_version": 2, "suite": "x", "runs": [], "x": -Infinity}',
    }
    for name, text in cases.items():
        put('results', name, text)

TOL = '''allow_missing_runs = false

[default]
absolute = 0.0
relative = 0.05
'''

def tolerances():
    put('tolerances', 'valid.toml', TOL)
    cases = {
        'negative-relative.toml': TOL.replace('relative = 0.05', 'relative = -0.05'),
        'nan-absolute.toml': TOL.replace('absolute = 0.0', 'absolute = nan'),
        'inf-relative.toml': TOL.replace('relative = 0.05', 'relative = inf'),
        'unknown-field.toml': TOL + 'slack = 3\n',
        'unknown-metric.toml': TOL + '[metrics.no_such_metric]\nabsolute = 1.0\n',
        'bad-toml.toml': '[default\n',
        'string-number.toml': TOL.replace('relative = 0.05', 'relative = "5%"'),
        'negative-metric.toml': TOL + '[metrics.palm_err_cm_mean]\nabsolute = -1.0\n',
        'bool-number.toml': TOL.replace('absolute = 0.0', 'absolute = true'),
        'timing-negative.toml': TOL + '[timing]\nrelative = -1.0\n',
    }
    for name, text in cases.items():
        put('tolerances', name, text)

def png_bytes(width, height, colour_type, bit_depth, rows, declared=None):
    def chunk(kind, data):
        return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data))
    w, h = declared or (width, height)
    ihdr = struct.pack('>IIBBBBB', w, h, bit_depth, colour_type, 0, 0, 0)
    raw = b''.join(b'\x00' + r for r in rows)
    return b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b'')

def pngs():
    grey16 = png_bytes(4, 2, 0, 16, [b'\x01\x00' * 4] * 2)
    rgb8 = png_bytes(4, 2, 2, 8, [b'\x10\x20\x30' * 4] * 2)
    grey8 = png_bytes(4, 2, 0, 8, [b'\xff' * 4] * 2)
    put('png', 'valid-depth.png', grey16)
    cases = {
        'truncated-depth.png': grey16[: len(grey16) // 2],
        'depth-is-rgb.png': rgb8,
        'depth-is-8-bit.png': grey8,
        'rgb-is-grey.png': grey16,
        'mask-is-rgb.png': rgb8,
        'not-png.png': b'GIF89a not a png',
        'empty.png': b'',
        'huge-header.png': png_bytes(4, 2, 0, 16, [b'\x01\x00' * 4] * 2, declared=(100000, 100000)),
        'zero-width.png': png_bytes(4, 2, 0, 16, [b'\x01\x00' * 4] * 2, declared=(0, 2)),
        'bad-crc.png': grey16[:29] + b'\x00\x00\x00\x00' + grey16[33:],
        'signature-only.png': b'\x89PNG\r\n\x1a\n',
    }
    for name, data in cases.items():
        put('png', name, data)

def stl_binary(triangles, declared=None):
    header = b'corpus'.ljust(80, b' ')
    body = b''
    for t in triangles:
        body += struct.pack('<12fH', 0, 0, 1, *t, 0)
    return header + struct.pack('<I', declared if declared is not None else len(triangles)) + body

def meshes():
    tri = (0, 0, 0, 1, 0, 0, 0, 1, 0)
    put('mesh', 'valid.stl', stl_binary([tri]))
    cases = {
        'huge-count.stl': stl_binary([tri], declared=100_000_000),
        'no-triangles.stl': stl_binary([]),
        'nan-vertex.stl': stl_binary([(0, 0, 0, float('nan'), 0, 0, 0, 1, 0)]),
        'ascii-broken.stl': 'solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n',
        'empty.stl': b'',
        'obj-bad-index.obj': 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n',
        'obj-empty.obj': '# nothing\n',
        'not-gltf.gltf': '{"asset": {"version": "2.0"}, "meshes": [',
        'gltf-huge-buffer.gltf': json.dumps({'asset': {'version': '2.0'}, 'buffers': [{'byteLength': 10**10, 'uri': 'none.bin'}]}),
        'gltf-no-scene.gltf': json.dumps({'asset': {'version': '2.0'}}),
        'dae-not-xml.dae': '<COLLADA><library_geometries>',
        'unknown.ply': 'ply\nformat ascii 1.0\n',
    }
    for name, data in cases.items():
        put('mesh', name, data)

if __name__ == '__main__':
    scenarios(); suites(); urdfs(); dhs(); estimates(); results(); tolerances(); pngs(); meshes()
