"""Independent reference for the grading tests: the lecture's rotation matrices (column vectors,
right-handed, Rodrigues' formula) and the usual mistakes students make, in plain Python floats,
so the tests build answers without asking the service what is right."""

import math


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def apply(m, p):
    v = list(p) + [1.0]
    out = [sum(m[i][k] * v[k] for k in range(4)) for i in range(4)]
    return [out[i] / out[3] for i in range(3)]


def transpose(m):
    return [[m[j][i] for j in range(4)] for i in range(4)]


def translate(t):
    return [[1, 0, 0, t[0]], [0, 1, 0, t[1]], [0, 0, 1, t[2]], [0, 0, 0, 1]]


def rotation(axis, radians, normalize=True):
    """cos·I + sin·[u]x + (1 - cos)·u·uT for the axis u ("x", "y", "z" or a vector)."""
    if isinstance(axis, str):
        axis = {"x": [1, 0, 0], "y": [0, 1, 0], "z": [0, 0, 1]}[axis]
    u = [float(a) for a in axis]
    if normalize:
        n = math.sqrt(sum(a * a for a in u))
        u = [a / n for a in u]
    c, s = math.cos(radians), math.sin(radians)
    x, y, z = u
    r = [[c + (1 - c) * x * x, (1 - c) * x * y - s * z, (1 - c) * x * z + s * y],
         [(1 - c) * y * x + s * z, c + (1 - c) * y * y, (1 - c) * y * z - s * x],
         [(1 - c) * z * x - s * y, (1 - c) * z * y + s * x, c + (1 - c) * z * z]]
    return [r[0] + [0], r[1] + [0], r[2] + [0], [0, 0, 0, 1]]


MISTAKES = ("transposed", "angle_sign", "radians_for_degrees", "translation_order",
            "axis_not_normalized", "translation_misplaced", "through_point_ignored")


def answer(request, mistakes=()):
    """{"matrix", "point"} for a /v1/transform rotation request, as a student who makes the
    given mistakes would write it: through_point_ignored rotates about the parallel axis
    through the origin (matrix and point); translation_misplaced writes the translation in the
    bottom row, the other convention's place (the point computed right)."""
    rot = request["rotation"]
    angle = float(rot["angle_deg"])
    radians = angle if "radians_for_degrees" in mistakes else math.radians(angle)
    if "angle_sign" in mistakes:
        radians = -radians
    r = rotation(rot["axis"], radians, normalize="axis_not_normalized" not in mistakes)
    if "through" in rot and "through_point_ignored" not in mistakes:
        c = rot["through"]
        minus = [-v for v in c]
        if "translation_order" in mistakes:
            m = matmul(translate(minus), matmul(r, translate(c)))
        else:
            m = matmul(translate(c), matmul(r, translate(minus)))
    else:
        m = r
    point = apply(m, request["point"]) if "point" in request else None
    if "translation_misplaced" in mistakes:  # the point itself computed right
        m = [m[0][:3] + [0], m[1][:3] + [0], m[2][:3] + [0], [m[0][3], m[1][3], m[2][3], 1]]
    if "transposed" in mistakes:
        m = transpose(m)
    out = {"matrix": [[round(v, 6) for v in row] for row in m]}
    if point is not None:
        out["point"] = [round(v, 6) for v in point]
    return out
