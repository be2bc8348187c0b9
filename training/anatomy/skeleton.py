"""Procedural anatomical skeleton of a template body, built on the anny rig, sized by the skin.

Frame: anny rest pose (A-pose), meters, z up, +x the body's left, -y its front. The left half
and the midline bones are built, the right half is the x-mirror (winding reversed), so the
result is exactly symmetric; a final safety pass keeps every vertex >= 5.5 mm under the skin.

Sizing. ``s = stature / 1.70 m`` scales the anatomical constants below; lengths come from the
rig joints (hip, knee, ankle, shoulder, elbow, wrist, finger and toe joints); positions of the
axial bones come from rays cast against the skin (back midline, chest sections, head).
Proportions used (adult references, rounded; L = the bone's length from the rig):

* Vertebral column, sacral promontory (0.085 s above the hip joints) to C1 (rig ``head``):
  cervical 21 %, thoracic 48.5 %, lumbar 30.5 % of the height; within a region segments grow
  caudally (top : bottom = 0.8 : 1); vertebral body = 78 % of a segment, disc the rest.
  Body half-widths C 9.5 mm, T 12 -> 19 mm, L 21 -> 25 mm (depth ~0.72 of width); end plates
  flare 12 %. Body centre 6.2 s cm (thoracic) / 7.5 s cm (lumbar) in front of the back skin,
  capped at 40-45 % of the local torso depth (the spinous tips then sit 1.5-2 cm under the
  skin, as palpable); cervical bodies at 58 % of the neck depth from the throat.
* Ribs: flattened sections 13 x 5.6 mm (mid ribs; 10 x 5 mm low), the curve follows the
  horizontal chest section shrunk by the soft tissue (3.6 cm over the rib angles, 2 cm on
  the flanks, 1.5 cm in front), in front clamped to the ellipse through the flank and sternum
  points (keeps ribs out of the breasts). Costochondral junctions at 150 -> 112 degrees
  around from the spine (ribs 1-10); costal cartilages 9 x 6 mm to the sternum (1-7) or the
  cartilage above (8-10); 11-12 float.
* Sternum under 1.3 cm of tissue: manubrium 5.0 s cm (width 5 -> 2.8 cm), body 10 s cm
  (2.8-3.4 cm), xiphoid 3.5 s cm; thickness 12 / 10 / 5 mm.
* Femur: head radius 0.053 L (L = hip to knee + 3 cm), neck 0.12 L long at 130 degrees to the
  shaft, shaft radius 0.031 L, condyles 0.19 L wide. Tibia: shaft radius 0.034 L, plateau
  half-width 0.10 L; fibula shaft 0.017 L, lateral malleolus 1.7 cm below the medial one.
  Patella 4.2 x 4.8 x 2 cm scaled by s.
* Humerus: head radius 0.072 L, shaft 0.035 L, epicondyles 0.20 L wide. Radius / ulna shafts
  0.045 / 0.042 of the forearm length, distal radius 0.13 L wide.
* Hands / feet: bones run between the rig's finger / toe joints, radius <= 0.85 of (depth of
  the bone axis under the skin - 5.5 mm), so small bones always fit their digit.
* Pelvis: iliac crest 0.135 s above the hip joint (male 0.145 s), ASIS 0.085 s; sacrum base
  11.5 cm wide (female) / 10.5 cm (male), 10-11 cm long; symphysis 3.5 / 4.5 cm tall; the
  ischial tuberosities sit at 0.70 (female) / 0.58 (male) of the hip-joint half-distance,
  giving the wider female subpubic angle. Obturator foramina are the holes of the closed
  pubo-ischial ring.
* Skull: rays from a centre near the eyes to the head skin, minus 6.5 mm scalp (+7 mm over
  the temporal muscles, +4 mm over the cheeks), flat cranial base 5.5 s cm below the eyes,
  raised in front to 7 mm above the palate (the template's oral cavity lies outside the
  skin), face clipped 8 mm behind the nasion; orbits (gaussian dents, 0.26 rad wide, 33 %
  deep, around the rig eyes) and the nasal aperture are dents; zygomatic arches 11 x 7 mm
  and the alveolar arch are tubes. The mandible is a U-shaped elliptical tube (22 x 10 mm
  nominal, thinner where the oral cavity leaves no room) through the deepest points of the
  jaw sections, with ramus, condyle and coronoid process.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from training.anatomy import bone_shapes as bs
from training.anatomy.bone_shapes import normalize

FRONT, UP = np.array([0.0, -1.0, 0.0]), np.array([0.0, 0.0, 1.0])
MIN_DEPTH = 0.008  # body bones: room for a wrap 1.5 mm off the bone and >= 2 mm of tissue over it
THIN_DEPTH = 0.0045  # hands and feet: thin digits leave no room for more


@dataclasses.dataclass(frozen=True)
class Skeleton:
    """Skeleton mesh in the template rest pose (meters)."""

    vertices: np.ndarray  # (N, 3) float64
    faces: np.ndarray  # (M, 3) int64, outward
    part_of_face: np.ndarray  # (M,) int64 into part_names
    part_names: list[str]
    bone_of_vertex: np.ndarray  # (N,) int64 rig bone index


class _Rig:
    def __init__(self, heads: np.ndarray, labels: list[str], parents: list[int]):
        self.heads, self.labels, self.parents = np.asarray(heads, float), list(labels), list(parents)
        self.index = {n: i for i, n in enumerate(self.labels)}

    def head(self, name: str) -> np.ndarray:
        return self.heads[self.index[name]]

    def tail(self, name: str, leaf_scale: float = 0.75) -> np.ndarray:
        """Child head; leaves extrapolate ``leaf_scale`` x the parent's length."""
        i = self.index[name]
        kids = [k for k, p in enumerate(self.parents) if p == i]
        if kids:
            return self.heads[kids[0]]
        p = self.parents[i]
        return self.heads[i] + (self.heads[i] - self.heads[p]) * leaf_scale


class _Parts:
    """Accumulates closed meshes per named part, left / midline / (mirrored) right."""

    def __init__(self):
        self.items: list[tuple[str, np.ndarray, np.ndarray, str, str]] = []  # name, v, f, bone, side
        self.depths: list[float] = []  # minimum depth under the skin per item, m

    def add(self, name: str, mesh: bs.Mesh, bone: str, side: str = "L", depth: float = MIN_DEPTH):
        self.items.append((name, mesh[0], mesh[1], bone, side))
        self.depths.append(depth)


def build_skeleton(skin_vertices: np.ndarray, faces: np.ndarray, bone_heads: np.ndarray,
                   bone_labels: list[str], bone_parents: list[int], sex: str) -> Skeleton:
    """Skeleton of a template body: skin (V, 3) m, faces (F, 3), rig heads (bones, 3) m."""
    assert sex in ("female", "male")
    q = bs.SkinQuery(skin_vertices, faces)
    rig = _Rig(bone_heads, bone_labels, bone_parents)
    s = float(np.ptp(skin_vertices[:, 2]) / 1.70)
    P = _Parts()
    col = _spine(P, q, rig, s)
    _thorax(P, q, rig, s, col)
    _skull(P, q, rig, s)
    _shoulder_arm(P, q, rig, s, col)
    _hand(P, q, rig)
    _pelvis(P, q, rig, s, sex, col)
    _leg(P, q, rig, s)
    _foot(P, q, rig)
    return _assemble(P, q, rig)


# ----------------------------------------------------------------------------------- helpers
def _hit(q: bs.SkinQuery, o, d, max_len: float = 0.4) -> np.ndarray:
    return q.ray_hits(np.atleast_2d(o), np.atleast_2d(d), max_len)


def _fill_missing(along: np.ndarray, hits: np.ndarray) -> np.ndarray:
    """Ray distances with misses (inf) filled by interpolation along the spine; a ray from a
    rig joint that lies on or outside the skin (a thin neck) hits nothing."""
    ok = np.isfinite(hits)
    if ok.all() or not ok.any():
        return hits
    order = np.argsort(along[ok])
    return np.where(ok, hits, np.interp(along, along[ok][order], hits[ok][order]))


def _fit_radius(q: bs.SkinQuery, path: np.ndarray, radii: np.ndarray, md: float = MIN_DEPTH) -> np.ndarray:
    """Radii (K,) or (K, 2) limited to 0.85 x (axis depth under the skin - md)."""
    room = np.maximum(0.85 * (q.signed_depth(path) - md), 0.0008)
    return np.minimum(radii, room[:, None] if np.ndim(radii) == 2 else room)


def _recenter(q, a: np.ndarray, b: np.ndarray, reach: float = 0.03) -> tuple[np.ndarray, np.ndarray]:
    """Move segment ends a, b (3,) to the centre of the skin's cross-section around the axis."""
    ax = normalize(b - a)
    e1 = normalize(np.cross(ax, [0.3, 0.5, 0.81]))
    e2 = np.cross(ax, e1)
    ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    dirs = np.cos(ang)[:, None] * e1 + np.sin(ang)[:, None] * e2
    out = []
    for p in (a, b):
        for _ in range(2):
            t = _hit(q, np.tile(p, (8, 1)), dirs, reach)
            t = np.where(np.isfinite(t), t, reach)
            p = p + ((t[:4] - t[4:]) / 2) @ dirs[:4] * 0.9
        out.append(p)
    return out[0], out[1]


def _long_bone(q, a, b, shaft, prox, dist, n=22, wp=0.12, wd=0.12, around=14, up=None, bend=None, md=MIN_DEPTH):
    t = np.linspace(0, 1, n)
    path = a + (b - a) * t[:, None]
    if bend is not None:
        path = path + np.sin(np.pi * t)[:, None] * bend
    r = bs.profile(t, shaft, prox, dist, wp, wd)
    return bs.tube(path, _fit_radius(q, path, r, md), around, up=up)


def _interp_curve(zs: np.ndarray, ys: np.ndarray, z: np.ndarray) -> np.ndarray:
    o = np.argsort(zs)
    return np.interp(z, zs[o], ys[o])


# ------------------------------------------------------------------------------------- spine
def _spine(P: _Parts, q, rig: _Rig, s: float) -> dict:
    hip = rig.head("upperleg01.L")
    z_pro, z_top = hip[2] + 0.085 * s, rig.head("head")[2] - 0.005
    names = [f"C{i}" for i in range(1, 8)] + [f"T{i}" for i in range(1, 13)] + [f"L{i}" for i in range(1, 6)]
    frac = {"C": 0.21, "T": 0.485, "L": 0.305}
    seg = []
    for reg, n in (("C", 7), ("T", 12), ("L", 5)):
        w = np.linspace(0.8, 1.0, n)
        if reg == "C":
            w[0] = 0.6
        seg += list(w / w.sum() * frac[reg] * (z_top - z_pro))
    tops = z_top - np.concatenate([[0], np.cumsum(seg)[:-1]])
    mids = tops - np.array(seg) / 2
    spine_bones = ["spine05", "spine04", "spine03", "spine02", "spine01", "neck01", "neck02", "neck03", "head"]
    rz = np.array([rig.head(b)[2] for b in spine_bones])
    ry = np.array([rig.head(b)[1] for b in spine_bones])
    y_in = _interp_curve(rz, ry, mids)
    o = np.stack([np.zeros_like(mids), y_in, mids], 1)
    back = y_in + _fill_missing(mids, _hit(q, o, np.tile([0, 1.0, 0], (len(o), 1))))
    front = y_in - _fill_missing(mids, _hit(q, o, np.tile(FRONT, (len(o), 1))))
    depth = back - front
    yb = np.empty_like(mids)
    for i, nm in enumerate(names):
        if nm[0] == "C":
            yb[i] = front[i] + 0.58 * depth[i]
        elif nm[0] == "T":
            yb[i] = back[i] - min(0.062 * s, 0.40 * depth[i])
        else:
            yb[i] = back[i] - min(0.075 * s, 0.45 * depth[i])
    yb = np.convolve(np.pad(yb, 2, mode="edge"), np.ones(5) / 5, mode="valid")
    centers = np.stack([np.zeros_like(mids), yb, mids], 1)
    tang = normalize(np.gradient(centers, axis=0) * -1)  # pointing up
    info = {"names": names, "centers": centers, "seg": np.array(seg), "tang": tang, "z_pro": z_pro,
            "back": back, "tp_tips": {}}
    for i, nm in enumerate(names):
        reg, k = nm[0], int(nm[1:])
        lvl = {"C": (k - 1) / 6, "T": (k - 1) / 11, "L": (k - 1) / 4}[reg]
        a = {"C": 0.0095, "T": 0.012 + 0.007 * lvl, "L": 0.021 + 0.004 * lvl}[reg] * s
        b = a * 0.72
        h = seg[i] * (0.72 if reg == "C" else 0.78 if reg == "L" else 0.8)
        c, t = centers[i], tang[i]
        parts = []
        if nm != "C1":
            zz = np.linspace(-h / 2, h / 2, 7)
            path = c + zz[:, None] * t
            fl = 1 + 0.12 * (np.abs(zz) / (h / 2)) ** 4
            parts.append(bs.tube(path, np.stack([b * fl, a * fl], 1), 16, up=np.array([0, 1.0, 0]), cap_rings=2))
        rf = {"C": 0.0075, "T": 0.0065, "L": 0.0085}[reg] * s * (1.35 if nm == "C1" else 1.0)
        ra = {"C": 0.003, "T": 0.0035, "L": 0.0045}[reg] * s
        yc = c[1] + (b if nm != "C1" else 0.004) + rf + ra * 0.5
        zc = c[2] + 0.15 * h
        ang = np.linspace(0, 2 * np.pi, 18, endpoint=False)
        loop = np.stack([1.2 * rf * np.sin(ang), yc - rf * np.cos(ang), np.full_like(ang, zc)], 1)
        parts.append(bs.tube(loop, np.full(len(ang), ra * (1.3 if nm == "C1" else 1.0)), 8, closed=True))
        # spinous process toward the back skin
        drop = {"C": 0.25, "T": 0.35 + 0.5 * np.sin(np.pi * lvl), "L": 0.1}[reg] * seg[i]
        base = np.array([0, yc + rf, zc])
        tip_y = back[i] - {"C": 0.024 if k < 7 else 0.014, "T": 0.015, "L": 0.02}[reg]
        length = np.clip(tip_y - base[1], 0.008, 0.05 * s)
        if nm != "C1":
            tip = base + np.array([0, length, -drop])
            sp = base + (tip - base) * np.linspace(0, 1, 6)[:, None]
            hr = {"C": 0.0045, "T": 0.006, "L": 0.010}[reg] * s
            rr = np.stack([np.linspace(hr, hr * 0.8, 6), np.full(6, 0.0028 * s)], 1)
            parts.append(bs.tube(sp, rr, 8, up=UP))
        # transverse processes (left, then mirrored)
        tx = {"C": a + 0.011 * s, "T": 0.026 * s + 0.004 * s * np.sin(np.pi * lvl), "L": a + 0.024 * s}[reg]
        if nm == "C1":
            tx = 0.036 * s
        ty = yc + {"C": -0.004, "T": 0.009, "L": 0.0}[reg] * s
        root = np.array([1.1 * rf, yc, zc])
        tip = np.array([tx, ty, zc + (0.003 if reg == "T" else 0.0)])
        info["tp_tips"][nm] = tip
        tp = root + (tip - root) * np.linspace(0, 1, 5)[:, None]
        tpm = bs.tube(tp, np.full(5, ra * (1.0 if reg != "L" else 0.9)), 8)
        parts += [tpm, bs.mirror_x(*tpm)]
        # articular processes: small blobs above and below the arch, both sides
        for dz in (0.45 * h, -0.45 * h):
            ap = bs.ellipsoid([0.9 * rf + ra, yc + 0.2 * rf, zc + dz - 0.15 * h], np.array([ra, ra, ra * 1.6]) * 1.1, n_lat=6, n_lon=8)
            parts += [ap, bs.mirror_x(*ap)]
        if nm == "C1":
            parts.append(bs.ellipsoid(c + np.array([0, 0.004, 0]), np.array([0.006, 0.004, 0.005]) * s, n_lat=6, n_lon=10))
        if nm == "C2":
            dens = c + t * np.linspace(h / 2, h / 2 + 0.013 * s, 4)[:, None]
            parts.append(bs.tube(dens, np.full(4, 0.0045 * s), 10))
        bone = spine_bones[max(int(np.searchsorted(rz, c[2])) - 1, 0)]
        P.add(f"vertebra_{nm}", _merge(parts), bone, "M")
    return info


def _merge(meshes: list[bs.Mesh]) -> bs.Mesh:
    vs, fs, off = [], [], 0
    for v, f in meshes:
        vs.append(v)
        fs.append(f + off)
        off += len(v)
    return np.concatenate(vs), np.concatenate(fs)


# ------------------------------------------------------------------------------------ thorax
def _thorax(P: _Parts, q, rig: _Rig, s: float, col: dict):
    names, centers = col["names"], col["centers"]
    T = {n: centers[i] for i, n in enumerate(names)}
    z_notch = rig.head("clavicle.L")[2] + 0.005
    L_man, L_body, L_xi = 0.05 * s, 0.10 * s, 0.035 * s
    zs = z_notch - np.linspace(0, L_man + L_body + L_xi, 24)
    y_in = np.interp(zs, [T["T12"][2], T["T1"][2]], [T["T12"][1], T["T1"][1]]) - 0.05 * s
    o = np.stack([np.zeros_like(zs), y_in, zs], 1)
    y_front = y_in - _fill_missing(zs, _hit(q, o, np.tile(FRONT, (len(o), 1))))
    y_st = np.convolve(np.pad(y_front, 2, mode="edge"), np.ones(5) / 5, "valid") + 0.013 + 0.005

    def st_at(z):
        return np.interp(-z, -zs, y_st)

    spans = (("manubrium", 0.0, L_man, (0.025, 0.014), 0.006),
             ("sternum_body", L_man + 0.002, L_man + L_body, (0.014, 0.017), 0.005),
             ("xiphoid_process", L_man + L_body + 0.002, L_man + L_body + L_xi, (0.008, 0.003), 0.0025))
    for name, d0, d1, (w0, w1), th in spans:
        z = z_notch - np.linspace(d0, d1, 10)
        path = np.stack([np.zeros(10), st_at(z), z], 1)
        w = np.linspace(w0, w1, 10) * s
        if name == "sternum_body":
            w = w * (1 + 0.12 * np.sin(np.linspace(0, np.pi, 10)))
        P.add(name, bs.tube(path, np.stack([np.full(10, th * s), w], 1), 14, up=FRONT, cap_rings=2), "spine01", "M")
    z_att = [z_notch - 0.015 * s, z_notch - L_man] + [z_notch - L_man - L_body * f for f in (0.22, 0.42, 0.6, 0.78, 0.97)]
    # chest sections: skin radius around the chest axis, per height and angle from the back
    zg = np.arange(T["T12"][2] - 0.12 * s, T["T1"][2] + 0.03, 0.01)
    th = np.radians(np.arange(0, 181, 7.5))
    yc_g = np.interp(zg, [T["T12"][2], T["T1"][2]], [T["T12"][1], T["T1"][1]]) - 0.05 * s
    Z, TH = np.meshgrid(zg, th, indexing="ij")
    org = np.stack([np.zeros(Z.size), np.repeat(yc_g, len(th)), Z.ravel()], 1)
    dirs = np.stack([np.sin(TH.ravel()), np.cos(TH.ravel()), np.zeros(Z.size)], 1)
    R = _hit(q, org, dirs, 0.35).reshape(Z.shape)
    # Rays that miss (the section's centre outside a thin lower chest) take the radius of the
    # nearest heights that hit, per angle.
    R = np.stack([_fill_missing(zg, R[:, j]) for j in range(R.shape[1])], 1)
    tissue = np.interp(np.degrees(th), [0, 30, 90, 150, 180], [0.048, 0.036, 0.02, 0.016, 0.015])
    Rr = np.maximum(R - tissue[None], 0.01 * s)
    A = Rr[:, 12:13]  # flank (90 deg)
    B = Rr[:, -1:]
    ell = 1 / np.sqrt((np.sin(th) / A) ** 2 + (np.cos(th) / B) ** 2)
    Rr = np.where(th[None] > np.pi / 2, np.minimum(Rr, ell), Rr)
    from scipy.interpolate import RegularGridInterpolator
    rad = RegularGridInterpolator((zg, th), Rr, bounds_error=False, fill_value=None)
    # the cage narrows upward (rib 1 ~ 55 % of the widest, lower-chest half-width)
    lower = (zg > T["T11"][2]) & (zg < T["T7"][2])
    a_max = 1.05 * (np.median(A[lower, 0]) if lower.any() else np.median(A))
    z_hi, z_wide = T["T1"][2] + 0.01, T["T8"][2]
    a_lim = a_max * (0.55 + 0.45 * np.sqrt(np.clip((z_hi - zg) / (z_hi - z_wide), 0, 1)))
    xs_g = np.minimum(1.0, a_lim / A[:, 0])

    def chest_pt(z, ang):
        r = rad(np.stack([z, ang], -1))
        yc = np.interp(z, [T["T12"][2], T["T1"][2]], [T["T12"][1], T["T1"][1]]) - 0.05 * s
        return np.stack([r * np.sin(ang) * np.interp(z, zg, xs_g), yc + r * np.cos(ang), z], -1)

    th_end = np.radians([150, 140, 138, 136, 134, 132, 130, 124, 118, 112, 100, 85])
    cart_ends = {}
    drops = np.array([0.0, 0.005, 0.01, 0.015, 0.02, 0.03, 0.04]) * s
    for k in range(1, 13):
        v = T[f"T{k}"]
        a_body = (0.012 + 0.007 * (k - 1) / 11) * s
        head = v + np.array([a_body + 0.002, 0.35 * a_body, 0.3 * col["seg"][k + 6]])
        tub = col["tp_tips"][f"T{k}"] + np.array([0, -0.004, 0])
        yc0 = np.interp(tub[2], [T["T12"][2], T["T1"][2]], [T["T12"][1], T["T1"][1]]) - 0.05 * s
        th0 = np.arctan2(tub[0], tub[1] - yc0) + np.radians(8)
        if k <= 7:
            z_end = z_att[k - 1] - drops[k - 1]
        elif k <= 10:
            z_end = z_att[6] - drops[6] - (0.03 + 0.027 * (k - 8)) * s
        else:
            z_end = tub[2] - 0.07 * s
        ang = np.linspace(th0, th_end[k - 1], 14)
        f = (ang - th0) / (th_end[k - 1] - th0)
        z = tub[2] + 0.006 * s * np.sin(np.pi * np.minimum(f * 3, 1)) - (tub[2] - z_end) * f ** 1.6
        pts = chest_pt(z, ang)
        path = bs.smooth_curve(np.concatenate([[head, 0.5 * (head + tub) + np.array([0, 0.002, 0]), tub], pts]), 40)
        t = np.linspace(0, 1, 40)
        hh = (0.0065 if k < 8 else 0.0055 if k < 11 else 0.0045) * s * (1 if k > 1 else 0.9)
        r = np.stack([np.interp(t, [0, 0.08, 0.25, 1], [0.004 * s, 0.0035 * s, hh, hh * 0.9]),
                      np.interp(t, [0, 0.08, 0.25, 1], [0.004 * s, 0.0032 * s, 0.0028 * s, 0.0026 * s])], 1)
        P.add(f"rib_L{k}", bs.tube(path, _fit_radius(q, path, r), 10, up=UP), spine_bone_for(rig, head[2]))
        if k <= 10:
            if k <= 7:
                end = np.array([0.012 * s + 0.004 * s * (k > 1), st_at(z_att[k - 1]) + 0.002, z_att[k - 1]])
                angs = np.linspace(th_end[k - 1], np.radians(172), 6)
                zz = np.linspace(z_end, end[2], 6)
                mid = chest_pt(zz, angs)[1:-1]
                ctrl = np.concatenate([[path[-1]], mid, [end]])
            else:
                tgt = cart_ends[k - 1]
                end = tgt[len(tgt) // 2]
                yc_e = np.interp(end[2], [T["T12"][2], T["T1"][2]], [T["T12"][1], T["T1"][1]]) - 0.05 * s
                angs = np.linspace(th_end[k - 1], np.arctan2(end[0], end[1] - yc_e), 5)
                mid = chest_pt(np.linspace(z_end, end[2], 5), angs)[1:-1]
                ctrl = np.concatenate([[path[-1]], mid, [end]])
            cp = bs.smooth_curve(ctrl, 16)
            cart_ends[k] = cp
            rc = np.stack([np.full(16, 0.0045 * s), np.full(16, 0.003 * s)], 1)
            P.add("costal_cartilage_L", bs.tube(cp, _fit_radius(q, cp, rc), 8, up=UP), "spine01")
    col["z_notch"], col["st_at"] = z_notch, st_at


def spine_bone_for(rig: _Rig, z: float) -> str:
    """The rig spine / neck bone spanning height z."""
    names = ["spine05", "spine04", "spine03", "spine02", "spine01", "neck01", "neck02", "neck03", "head"]
    zs = np.array([rig.head(n)[2] for n in names])
    return names[max(int(np.searchsorted(zs, z)) - 1, 0)]


# ------------------------------------------------------------------------------------- skull
def _skull(P: _Parts, q, rig: _Rig, s: float):
    eye = rig.head("eye.L")
    z_eye = eye[2]
    hy = rig.head("head")[1]
    o = np.array([0, hy, z_eye + 0.01])
    yf = hy - _hit(q, o, FRONT)[0]
    yb = hy + _hit(q, o, -FRONT)[0]
    C = np.array([0.0, 0.5 * (yf + yb) + 0.008, z_eye + 0.012])
    y_nasion = C[1] - _hit(q, C * [1, 1, 0] + [0, 0, z_eye + 0.005], FRONT)[0]
    z_base = z_eye - 0.055 * s
    o_pal = np.array([0, C[1] - 0.045 * s, z_eye - 0.01])
    z_pal = max(z_base, o_pal[2] - _hit(q, o_pal, -UP, 0.1)[0] + 0.007) if np.isfinite(_hit(q, o_pal, -UP, 0.1)[0]) else z_base
    frame = np.stack([FRONT * -1, np.array([-1.0, 0, 0]), UP], 1)  # local x = back, y = right

    def shape(d):
        w = d @ frame.T  # world directions
        coarse = normalize(np.random.default_rng(0).normal(size=(450, 3)))
        coarse = np.concatenate([coarse, coarse * [-1, 1, 1]])
        Rc = _hit(q, np.tile(C, (len(coarse), 1)), coarse, 0.14)
        Rc = np.where(np.isfinite(Rc), Rc, 0.14)
        from scipy.spatial import cKDTree
        dd, jj = cKDTree(coarse).query(w, k=6)
        R = Rc[jj].min(1) * 0.6 + 0.4 * (Rc[jj] * (1 / (dd + 1e-3))).sum(1) / (1 / (dd + 1e-3)).sum(1)
        temporal = np.exp(-((w[:, 2] - 0.15) / 0.3) ** 2) * w[:, 0] ** 2
        cheek = np.clip(-w[:, 1], 0, 1) * np.clip(-w[:, 2] * 3, 0, 1)
        r = R - 0.0065 - 0.007 * temporal - 0.004 * cheek
        p = C + r[:, None] * w
        zf = z_base + (z_pal - z_base) * np.clip((-w[:, 1] - 0.2) * 2.5, 0, 1) * np.clip(1 - np.abs(w[:, 0]) * 1.5, 0, 1)
        low = p[:, 2] < zf
        r = np.where(low, (zf - C[2]) / np.minimum(w[:, 2], -1e-6), r)
        p = C + r[:, None] * w
        fr = p[:, 1] < y_nasion + 0.008
        r = np.where(fr, (y_nasion + 0.008 - C[1]) / np.minimum(w[:, 1], -1e-6), r)
        p = C + r[:, None] * w
        dent = np.zeros(len(w))
        for sx in (1, -1):
            e = normalize(eye * [sx, 1, 1] - C)
            ang = np.arccos(np.clip(w @ e, -1, 1))
            dent += 0.33 * np.exp(-(ang / 0.26) ** 4)
        nz = normalize(np.array([0, y_nasion + 0.008, z_eye - 0.028]) - C)
        dx, dz = w[:, 0], w[:, 2] - nz[2]
        dent += 0.16 * np.exp(-((dx / 0.09) ** 2 + (dz / 0.16) ** 2) * 2) * (w[:, 1] < -0.3)
        return ((p - C) * (1 - dent)[:, None]) @ frame
    parts = [bs.star_surface(C, frame, shape, 40, 56)]
    # zygomatic arches and the upper alveolar arch
    z_z = z_eye - 0.022 * s
    ang = np.radians(np.linspace(150, 100, 7))
    dirs = np.stack([np.sin(ang), np.cos(ang), np.zeros(7)], 1)
    oz = np.tile([0, C[1], z_z], (7, 1))
    pz = oz + dirs * (_hit(q, oz, dirs) - 0.011)[:, None]
    zyg = bs.tube(bs.smooth_curve(pz, 14), np.stack([np.full(14, 0.0055 * s), np.full(14, 0.0035 * s)], 1), 8, up=UP)
    ang = np.radians(np.linspace(180, 120, 6))
    dirs = np.stack([np.sin(ang), np.cos(ang), np.zeros(6)], 1)
    oa = np.tile([0, C[1], z_base + 0.004], (6, 1))
    pa = oa + dirs * (_hit(q, oa, dirs) - 0.016)[:, None]
    pa[:, 1] = np.maximum(pa[:, 1], y_nasion + 0.006)
    pa[0, 0] = -0.002
    alv = bs.tube(bs.smooth_curve(pa, 12), np.full(12, 0.0055 * s), 10)
    for m in (zyg, alv):
        parts += [m, bs.mirror_x(*m)]
    P.add("skull", _merge(parts), "head", "M")
    # mandible: along the jaw, at the deepest spot of each section around the oral cavity
    # (the template's mouth cavity is outside the skin, so the body sits under its floor)
    ang = np.radians(np.linspace(180, 100, 8))
    zc = np.linspace(z_base - 0.065 * s, z_base - 0.012, 15)
    A_, Z_ = np.meshgrid(ang, zc, indexing="ij")
    ax_o = np.stack([np.zeros(A_.size), np.full(A_.size, C[1]), Z_.ravel()], 1)
    dirs = np.stack([np.sin(A_.ravel()), np.cos(A_.ravel()), np.zeros(A_.size)], 1)
    Rs = 0.2 - _hit(q, ax_o + dirs * 0.2, -dirs, 0.2)  # from outside: the outer face skin
    Rs = np.where(np.isfinite(Rs), Rs, 0.0)
    inset = np.linspace(0.008, 0.03, 6)
    cand = ax_o[:, None] + dirs[:, None] * (Rs[:, None] - inset[None])[..., None]
    dep = q.signed_depth(cand.reshape(-1, 3), 0.02).reshape(len(ang), -1)
    z_t = np.linspace(z_base - 0.047 * s, z_base - 0.03 * s, len(ang))
    dep -= 0.5 * np.abs(cand[..., 2].reshape(len(ang), -1) - z_t[:, None]) + 0.25 * np.tile(inset, 15)[None]
    pm = cand.reshape(len(ang), -1, 3)[np.arange(len(ang)), np.argmax(dep, 1)]
    pm[0, 0] = -0.002
    pm = np.array([np.convolve(np.pad(pm[:, i], 1, mode="edge"), [0.25, 0.5, 0.25], "valid") for i in range(3)]).T
    pm[0, 0] = -0.002
    x_gon = pm[-1, 0] - 0.002
    gon = np.array([x_gon, C[1] + 0.006, z_base - 0.024 * s])
    body = bs.smooth_curve(np.concatenate([pm, [gon]]), 22)
    hb = 0.011 * s
    r = np.stack([np.linspace(hb * 1.1, hb * 0.85, 22), np.full(22, 0.005 * s)], 1)
    condyle = np.array([x_gon + 0.002, C[1] + 0.012, z_base + 0.006])
    ram = bs.smooth_curve(np.array([gon + [0, -0.004, 0.004], gon + [0.001, -0.002, 0.016], condyle]), 10)
    rr = np.stack([np.linspace(0.011, 0.007, 10) * s, np.full(10, 0.004 * s)], 1)
    cor = bs.tube(np.linspace(gon + [0, -0.012, 0.02], [x_gon - 0.004, C[1] - 0.012, z_base + 0.004], 5),
                  np.full(5, 0.0035 * s), 8)
    m = _merge([bs.tube(body, _fit_radius(q, body, r), 12, up=UP), bs.tube(ram, _fit_radius(q, ram, rr), 10, up=FRONT),
                bs.ellipsoid(condyle, np.array([0.009, 0.005, 0.005]) * s, n_lat=6, n_lon=10), cor])
    P.add("mandible", _merge([m, bs.mirror_x(*m)]), "head", "M")


# ------------------------------------------------------------------------------ shoulder/arm
def _arm_frame(rig: _Rig):
    S, E, W = rig.head("upperarm01.L"), rig.head("lowerarm01.L"), rig.head("wrist.L")
    u = normalize(E - S)
    lat = normalize(np.cross(FRONT, u))
    post = normalize(np.cross(lat, u))
    return S, E, W, u, lat, post


def _shoulder_arm(P: _Parts, q, rig: _Rig, s: float, col: dict):
    S, E, W, u, lat, post = _arm_frame(rig)
    L = np.linalg.norm(E - S) + 0.02
    rh = 0.072 * L
    # humerus
    P.add("humerus_L", _merge([
        bs.ellipsoid(S, [rh, rh, rh], n_lat=12, n_lon=16),
        bs.ellipsoid(S + lat * 0.8 * rh + u * 0.2 * rh - post * 0.1 * rh, [0.6 * rh] * 3, n_lat=8, n_lon=10),
        _long_bone(q, S + lat * 0.45 * rh + u * 0.5 * rh, E - u * 0.012, 0.035 * L, 0.75 * rh, 0.05 * L, wp=0.15, wd=0.1),
        bs.ellipsoid(E - u * 0.014, np.array([0.1 * L, 0.016, 0.012]), bs.frame_from(u, lat) @ np.eye(3)[[0, 1, 2]], 8, 12),
        bs.tube(np.linspace(E - lat * 0.02, E + lat * 0.02, 5), np.full(5, 0.011 * s), 12),
    ]), "upperarm01.L")
    # radius and ulna
    thumb = rig.head("finger1-1.L") - rig.head("finger5-1.L")
    fa = normalize(W - E)
    thumb = normalize(thumb - np.dot(thumb, fa) * fa)
    Lf = np.linalg.norm(W - E)
    r_top = E + lat * 0.012 - u * 0.0 + fa * 0.012
    r_bot = W + thumb * 0.010 - fa * 0.006
    u_top = E - lat * 0.006 + post * 0.006 - fa * 0.0
    u_bot = W - thumb * 0.011 - fa * 0.012
    sep = normalize(np.cross(fa, post)) * 0.003
    P.add("radius_L", _merge([
        bs.ellipsoid(r_top, [0.011 * s, 0.011 * s, 0.006 * s], bs.frame_from(fa, lat), 6, 12),
        _long_bone(q, r_top, r_bot, 0.045 * Lf * 0.5, 0.009 * s, 0.065 * Lf * 0.5 * 2.0, wp=0.08, wd=0.12, bend=sep * 2)]),
        "lowerarm01.L")
    P.add("ulna_L", _merge([
        bs.ellipsoid(E + post * 0.016 + u * 0.006, [0.009 * s, 0.009 * s, 0.013 * s], bs.frame_from(u, lat), 6, 12),
        _long_bone(q, u_top + post * 0.006, u_bot, 0.042 * Lf * 0.5, 0.012 * s, 0.007 * s, wp=0.15, wd=0.06, bend=-sep * 2)]),
        "lowerarm01.L")
    # clavicle: S-curve from the sternal notch to the acromion
    sc = np.array([0.018 * s, col["st_at"](col["z_notch"]) + 0.004, col["z_notch"] + 0.002])
    ac = S + UP * (rh + 0.012) - lat * 0.012 + post * 0.002
    t = np.linspace(0, 1, 24)
    path = sc + (ac - sc) * t[:, None]
    path = path + FRONT[None] * np.where(t < 0.65, 0.011 * np.sin(np.pi * t / 0.65), -0.007 * np.sin(np.pi * (t - 0.65) / 0.35))[:, None] * s
    path[:, 2] += 0.008 * np.sin(np.pi * t) * s
    r = np.stack([np.interp(t, [0, 0.15, 0.7, 1], [0.008, 0.006, 0.0055, 0.0045]) * s,
                  np.interp(t, [0, 0.15, 0.7, 1], [0.008, 0.006, 0.0055, 0.008]) * s], 1)
    P.add("clavicle_L", bs.tube(path, _fit_radius(q, path, r), 12, up=UP), "clavicle.L")
    # scapula: curved plate 1.6 cm under the back skin, spine, acromion, coracoid, glenoid
    T = dict(zip(col["names"], col["centers"]))
    z_sup, z_inf = T["T2"][2], T["T7"][2]
    glen = S - lat * (rh + 0.006) + post * 0.004
    sup = np.array([0.075 * s, 0, z_sup + 0.01])
    inf = np.array([0.085 * s, 0, z_inf])
    nu, nv = 16, 12
    med = np.linspace(sup, inf, nu)
    med[:, 0] -= 0.012 * s * np.sin(np.linspace(0, np.pi, nu))
    lat_b = np.linspace(glen + post * 0.01 - UP * 0.02, inf + [0.004, 0, 0.003], nu)
    grid = med[:, None] + (lat_b - med)[:, None] * np.linspace(0, 1, nv)[None, :, None]
    flat = grid.reshape(-1, 3)
    org = np.stack([flat[:, 0], np.full(len(flat), T["T5"][1] - 0.01), flat[:, 2]], 1)
    yb = org[:, 1] + _hit(q, org, np.tile(-FRONT, (len(org), 1)))
    flat[:, 1] = np.where(np.isfinite(yb), yb - 0.016, glen[1])
    grid = flat.reshape(nu, nv, 3)
    grid[:, -1, 1] = np.minimum(grid[:, -1, 1], np.linspace(glen[1] + 0.01, grid[-1, -1, 1], nu))
    thick = 0.004 + 0.004 * np.linspace(0, 1, nv)[None, :] ** 3 * np.ones((nu, 1))
    spine_a = grid[4, 0] + [0, 0.004, 0]
    acro = ac + lat * 0.01 + post * 0.004 - UP * 0.004
    spine_path = bs.smooth_curve(np.array([spine_a, 0.5 * (spine_a + acro) + [0, 0.012, 0.005], acro]), 16)
    sr = np.stack([np.linspace(0.004, 0.009, 16) * s, np.linspace(0.003, 0.0045, 16) * s], 1)
    cor = bs.smooth_curve(np.array([glen + UP * 0.015 - lat * 0.006, glen + UP * 0.022 + FRONT * 0.015, glen + UP * 0.018 + FRONT * 0.03 + lat * 0.008]), 8)
    P.add("scapula_L", _merge([
        bs.thick_sheet(grid, thick * s),
        bs.tube(spine_path, _fit_radius(q, spine_path, sr), 10, up=-FRONT),
        bs.tube(cor, _fit_radius(q, cor, np.full(8, 0.005 * s)), 8),
        bs.ellipsoid(glen, np.array([0.006, 0.013, 0.018]) * s, bs.frame_from(UP, lat), 6, 10)]), "shoulder01.L")


# -------------------------------------------------------------------------------------- hand
def _hand(P: _Parts, q, rig: _Rig):
    W = rig.head("wrist.L")
    mcp = {d: rig.head(f"finger{d}-1.L") for d in range(2, 6)}
    rig_mc = {d: rig.head(f"metacarpal{d - 1}.L") for d in range(2, 6)}
    side = normalize(rig.head("finger2-1.L") - rig.head("finger5-1.L"))
    bases = {}
    for j, d in enumerate(range(2, 6)):
        base = rig_mc[d] + 0.1 * (mcp[d] - rig_mc[d]) + side * (0.006 - 0.004 * j)
        bases[d] = base
        m = _long_bone(q, base, mcp[d] - normalize(mcp[d] - base) * 0.004, 0.0032, 0.0055, 0.005, 14, wp=0.15, wd=0.15, around=10, md=THIN_DEPTH)
        P.add(f"metacarpal_L{d}", m, f"metacarpal{d - 1}.L", depth=THIN_DEPTH)
    th0, th1 = rig.head("finger1-1.L"), rig.head("finger1-2.L")
    P.add("metacarpal_L1", _long_bone(q, th0, th1 - normalize(th1 - th0) * 0.003, 0.0036, 0.0055, 0.0055, 12, around=10, md=THIN_DEPTH), "finger1-1.L", depth=THIN_DEPTH)
    for d in range(1, 6):
        chain = [f"finger{d}-{k}" + ".L" for k in ((2, 3) if d == 1 else (1, 2, 3))]
        for k, b in enumerate(chain):
            a, e = _recenter(q, rig.head(b), rig.tail(b, 0.6), 0.02)
            ax = normalize(e - a)
            r = 0.0042 - 0.0006 * k - 0.0004 * (d == 5)
            m = _long_bone(q, a + ax * 0.0015, e - ax * (0.0015 if k < len(chain) - 1 else 0.003), r * 0.7, r, r * 0.85, 10, around=10, md=THIN_DEPTH)
            P.add(f"phalanx_hand_L{d}_{k + 1}", m, b, depth=THIN_DEPTH)
    # carpals: two rows of four between the wrist joint and the metacarpal bases
    mb = np.mean(list(bases.values()), 0)
    ax = normalize(mb - W)
    nrm = normalize(np.cross(ax, side))
    fr = np.stack([side, nrm, ax], 1)
    carp = []
    for row, tt in ((0, 0.3), (1, 0.72)):
        for j, off in enumerate(np.linspace(0.011, -0.011, 4)):
            c = W + (mb - W) * tt + side * off * (1.1 if row else 1.0) + nrm * (0.003 if (row == 0 and j == 3) else 0)
            carp.append(bs.ellipsoid(c, np.array([0.0048, 0.0055, 0.006]), fr, 6, 8))
    P.add("carpals_L", _merge(carp), "wrist.L", depth=THIN_DEPTH)


# ------------------------------------------------------------------------------------ pelvis
def _closed_curve(ctrl: np.ndarray, n: int) -> np.ndarray:
    """Closed Catmull-Rom loop through control points (k, 3), n samples."""
    ext = np.concatenate([ctrl[-1:], ctrl, ctrl[:2]])
    c = bs.smooth_curve(ext, (len(ext) - 1) * 12 + 1)[12:12 * (len(ctrl) + 1)]
    return c[np.linspace(0, len(c), n, endpoint=False).astype(int)]


def _pelvis(P: _Parts, q, rig: _Rig, s: float, sex: str, col: dict):
    fem = sex == "female"
    H = rig.head("upperleg01.L")
    L = np.linalg.norm(rig.head("lowerleg01.L") - H) + 0.03
    r_fh = 0.053 * L
    z_pro = col["z_pro"]
    L5 = col["centers"][col["names"].index("L5")]

    def front_y(x, z, yi):
        return yi - _hit(q, [x, yi, z], FRONT)[0]

    def back_y(x, z, yi):
        return yi + _hit(q, [x, yi, z], -FRONT)[0]

    z_cr = H[2] + (0.135 if fem else 0.145) * s
    z_as = H[2] + 0.085 * s
    x_as = H[0] + 0.012 * s
    asis = np.array([x_as, front_y(x_as, z_as, H[1]) + 0.014, z_as])
    x_top = _hit(q, [0, H[1] + 0.01, z_cr], [1.0, 0, 0])[0] - 0.02
    top = np.array([x_top, H[1] + 0.01, z_cr])
    xb = 0.06 * s
    cback = np.array([xb, back_y(xb, z_cr - 0.015, L5[1]) - 0.028, z_cr - 0.015])
    psis = np.array([0.035 * s, back_y(0.035 * s, z_as, L5[1]) - 0.02, z_as])
    crest = bs.smooth_curve(np.array([asis, 0.5 * (asis + top) + [0.004, 0, 0.012], top, cback, psis]), 18)
    bottom = bs.smooth_curve(np.array([H + [0, -0.026, 0.026], H + [-0.004, -0.004, 0.034], H + [-0.012, 0.02, 0.034],
                                       [0.048 * s, psis[1] - 0.012, z_pro - 0.03], psis + [0.004, -0.008, -0.025]]), 18)
    v = np.linspace(0, 1, 12)
    grid = bottom[:, None] + (crest - bottom)[:, None] * v[None, :, None]
    grid[:, :, 0] += 0.008 * s * np.sin(np.pi * v)[None] * np.sin(np.linspace(0, np.pi, 18))[:, None]
    thick = (0.006 + 0.006 * v[None] ** 6) * np.ones((18, 1)) * s
    a = normalize(np.array([1.0, 0, 0]) - 0.55 * UP + 0.35 * FRONT)
    ang = np.linspace(0, 2 * np.pi, 20, endpoint=False)
    e1 = normalize(np.cross(a, UP))
    e2 = np.cross(a, e1)
    rim = H + a * 0.004 + (r_fh + 0.004) * (np.cos(ang)[:, None] * e1 + np.sin(ang)[:, None] * e2)
    z_st = H[2] + 0.008 * s
    y_sym = front_y(0.0, z_st - 0.02, H[1]) + (0.03 if fem else 0.025)
    h_sym = (0.035 if fem else 0.045) * s
    x_it = (0.70 if fem else 0.58) * H[0]
    ring = np.array([H + [-0.006, -0.02, -0.014], [0.034 * s, y_sym + 0.006, z_st - 0.004], [0.011, y_sym, z_st - 0.01],
                     [0.012 + 0.004 * fem, y_sym + 0.008, z_st - h_sym], [0.5 * (0.012 + x_it), H[1] + 0.01, H[2] - 0.055 * s],
                     [x_it, H[1] + 0.03 * s, H[2] - 0.065 * s], H + [-0.014, 0.026, -0.024], H + [-0.014, 0.0, -0.03]])
    loop = _closed_curve(ring, 40)
    rr = np.interp(np.linspace(0, 8, 40, endpoint=False), np.arange(9),
                   np.array([0.007, 0.0065, 0.0085, 0.0075, 0.0055, 0.011, 0.009, 0.009, 0.007]) * s)
    P.add("hip_bone_L", _merge([
        bs.thick_sheet(grid, thick), bs.tube(rim, np.full(20, 0.0055 * s), 8, closed=True),
        bs.ellipsoid(H - a * (r_fh - 0.002), [r_fh + 0.008, r_fh + 0.008, 0.011], bs.frame_from(a, UP), 8, 14),
        bs.tube(loop, _fit_radius(q, loop, rr), 10, closed=True)]), "pelvis.L")
    P.add("pubic_symphysis", bs.ellipsoid([0, y_sym + 0.005, z_st - 0.01 - h_sym / 2 + 0.005],
                                          [0.0045, 0.007 * s, h_sym / 2], np.eye(3), 6, 10), "root", "M")
    # sacrum: curved wedge, posterior face 1.8 cm under the back skin; coccyx below
    Ls = (0.105 if fem else 0.115) * s
    t = np.linspace(0, 1, 10)
    zs = z_pro - 0.008 - Ls * t
    y0 = L5[1] + 0.004
    yb = np.array([back_y(0, z, y0) for z in zs])
    th = (0.04 * (1 - t) + 0.012) * s
    yc = np.minimum(y0 + 0.05 * s * t + 0.01 * t, yb - 0.02 - th / 2)
    w = (0.0575 if fem else 0.0525) * s * (1 - 0.82 * t ** 1.1)
    xs = np.linspace(-1, 1, 9)
    grid = np.stack([xs[:, None] * w[None], yc[None] - 0.01 * xs[:, None] ** 2 * (1 - t[None]) * s,
                     np.broadcast_to(zs[None], (9, 10))], -1)
    P.add("sacrum", _merge([bs.thick_sheet(grid, th[None] * (1 - 0.5 * xs[:, None] ** 2) * np.ones((9, 1))),
                            bs.ellipsoid([0, y0 + 0.002, z_pro - 0.012], np.array([0.021, 0.015, 0.01]) * s, np.eye(3), 6, 12)]),
          "root", "M")
    cc, cy = [], yc[-1]
    for i in range(4):
        z = zs[-1] - 0.008 - 0.009 * i * s
        cy = cy - 0.002 * i
        r = (0.008 - 0.0013 * i) * s
        cc.append(bs.ellipsoid([0, cy, z], [r * 1.3, r, r * 0.7], np.eye(3), 6, 10))
    P.add("coccyx", _merge(cc), "root", "M")


# --------------------------------------------------------------------------------------- leg
def _leg(P: _Parts, q, rig: _Rig, s: float):
    H, K, A = rig.head("upperleg01.L"), rig.head("lowerleg01.L"), rig.head("foot.L")
    u = normalize(K - H)
    lat = normalize(np.cross(FRONT, u))
    post = normalize(np.cross(lat, u))
    L = np.linalg.norm(K - H) + 0.03
    r_fh = 0.053 * L
    neck_end = H + lat * 0.12 * L * 0.85 - UP * 0.12 * L * 0.5 + post * 0.006
    top = neck_end + UP * 0.012
    P.add("femur_L", _merge([
        bs.ellipsoid(H, [r_fh] * 3, n_lat=12, n_lon=16),
        bs.tube(np.linspace(H, neck_end, 6), np.full(6, 0.62 * r_fh), 12),
        bs.ellipsoid(neck_end + lat * 0.01 + UP * 0.012 + post * 0.006, np.array([0.013, 0.016, 0.022]) * s, bs.frame_from(u, post), 8, 12),
        bs.ellipsoid(neck_end - UP * 0.04 - lat * 0.014 + post * 0.01, np.array([0.008, 0.008, 0.011]) * s, n_lat=6, n_lon=8),
        _long_bone(q, top, K + UP * 0.03 - post * 0.002, 0.031 * L, 0.045 * L, 0.05 * L, 26, 0.1, 0.12, 16, bend=FRONT * 0.008),
        bs.ellipsoid(K + UP * 0.018 + lat * 0.021 + post * 0.006, np.array([0.015, 0.024, 0.02]) * s, bs.frame_from(UP, lat), 8, 12),
        bs.ellipsoid(K + UP * 0.018 - lat * 0.021 + post * 0.006, np.array([0.015, 0.024, 0.021]) * s, bs.frame_from(UP, lat), 8, 12),
    ]), "upperleg01.L")
    d_front = _hit(q, K + UP * 0.02, FRONT)[0]
    pc = K + UP * 0.02 + FRONT * (d_front - 0.018)
    P.add("patella_L", bs.ellipsoid(pc, np.array([0.021, 0.009, 0.024]) * s, np.stack([lat, FRONT, UP], 1), 8, 14), "lowerleg01.L")
    Lt = np.linalg.norm(A - K)
    ut = normalize(A - K)
    t = np.linspace(0, 1, 24)
    path = K - ut * 0.006 + (A + ut * -0.012 - K + ut * 0.006) * t[:, None]
    r = np.stack([bs.profile(t, 0.034 * Lt, 0.10 * Lt, 0.062 * Lt, 0.1, 0.09), bs.profile(t, 0.032 * Lt, 0.068 * Lt, 0.05 * Lt, 0.1, 0.09)], 1)
    P.add("tibia_L", _merge([
        bs.tube(path, _fit_radius(q, path, r), 16, up=lat),
        bs.ellipsoid(A - lat * 0.018 + UP * 0.004, np.array([0.006, 0.009, 0.013]) * s, np.stack([lat, FRONT, UP], 1), 6, 10),
        bs.ellipsoid(K - UP * 0.05 + FRONT * 0.022, np.array([0.01, 0.007, 0.016]) * s, np.eye(3), 6, 10)]), "lowerleg01.L")
    fh = K + lat * 0.034 + post * 0.016 - UP * 0.04
    fl = A + lat * 0.024 + post * 0.006 - UP * 0.012
    P.add("fibula_L", _long_bone(q, fh, fl, 0.017 * Lt * 0.45, 0.011 * s, 0.009 * s, 24, 0.06, 0.08, 10), "lowerleg01.L")


# -------------------------------------------------------------------------------------- foot
def _foot(P: _Parts, q, rig: _Rig):
    A = rig.head("foot.L")
    mtp = {d: rig.head(f"toe{d}-1.L") for d in range(1, 6)}
    fwd = np.mean(list(mtp.values()), 0) - A
    fwd = normalize(fwd - np.dot(fwd, UP) * UP)
    lat = normalize(np.cross(UP, fwd))
    fr = np.stack([lat, fwd, UP], 1)
    P.add("talus_L", _merge([bs.ellipsoid(A - UP * 0.012 + fwd * 0.006, [0.014, 0.022, 0.012], fr, 8, 12),
                             bs.ellipsoid(A + fwd * 0.03 - UP * 0.02 - lat * 0.004, [0.011, 0.011, 0.01], fr, 6, 10)]), "foot.L")
    o = A - UP * 0.035
    heel = o - fwd * (_hit(q, o, -fwd)[0] - 0.012) - UP * 0.005
    cp = bs.smooth_curve(np.array([A + fwd * 0.045 - UP * 0.036 + lat * 0.01, A - UP * 0.038 + lat * 0.004, heel]), 14)
    cr = np.stack([np.linspace(0.011, 0.017, 14), np.linspace(0.009, 0.012, 14)], 1)
    P.add("calcaneus_L", bs.tube(cp, _fit_radius(q, cp, cr, THIN_DEPTH), 14, up=UP), "foot.L", depth=THIN_DEPTH)
    P.add("navicular_L", bs.ellipsoid(A + fwd * 0.047 - UP * 0.022 - lat * 0.01, [0.012, 0.007, 0.01], fr, 6, 10), "foot.L", depth=THIN_DEPTH)
    P.add("cuboid_L", bs.ellipsoid(A + fwd * 0.06 - UP * 0.034 + lat * 0.015, [0.01, 0.011, 0.009], fr, 6, 10), "foot.L", depth=THIN_DEPTH)
    P.add("cuneiforms_L", _merge([bs.ellipsoid(A + fwd * 0.064 - UP * (0.028 + 0.002 * j) + lat * x, [0.0055, 0.009, 0.009], fr, 6, 8)
                                   for j, x in enumerate((-0.017, -0.006, 0.004))]), "foot.L", depth=THIN_DEPTH)
    for d in range(1, 6):
        base = A + (mtp[d] - A) * 0.5 + UP * 0.006
        rs, re = (0.0065, 0.0085) if d == 1 else (0.0035, 0.005)
        P.add(f"metatarsal_L{d}", _long_bone(q, base, mtp[d] - normalize(mtp[d] - base) * 0.004, rs, re, re, 14, 0.15, 0.15, 10, md=THIN_DEPTH), "foot.L", depth=THIN_DEPTH)
        chain = [f"toe{d}-{k}.L" for k in ((1, 2) if d == 1 else (1, 2, 3))]
        for k, b in enumerate(chain):
            a, e = _recenter(q, rig.head(b), rig.tail(b, 0.6), 0.02)
            ax = normalize(e - a)
            r = (0.0062 if d == 1 else 0.0036) - 0.0005 * k
            P.add(f"phalanx_foot_L{d}_{k + 1}", _long_bone(q, a + ax * 0.0015, e - ax * 0.002, r * 0.72, r, r * 0.9, 8, around=8, md=THIN_DEPTH), b, depth=THIN_DEPTH)


# ---------------------------------------------------------------------------------- assemble
def _assemble(P: _Parts, q, rig: _Rig) -> Skeleton:
    from scipy.spatial import cKDTree
    items = P.items
    perms = {}
    for i, (name, v, _faces, _bone, side) in enumerate(items):  # mirror pairing of midline vertices
        if side == "M":
            d, j = cKDTree(v).query(v * [-1, 1, 1])
            assert d.max() < 2e-4, f"{name} is not built symmetric"
            perms[i] = j
    target = np.concatenate([np.full(len(it[1]), dep) for it, dep in zip(items, P.depths)])
    allv = bs.push_inside(q, np.concatenate([it[1] for it in items]), target)
    out, off = [], 0
    for i, ((name, v0, f, bone, side), md) in enumerate(zip(items, P.depths)):
        v = allv[off:off + len(v0)]
        off += len(v0)
        if bs.signed_volume(v, f) < 0.5 * bs.signed_volume(v0, f):
            # crushed by the push (digit thinner than the bone): a scaled copy around the
            # deepest pushed vertex, small enough to stay md deep (distance is 1-Lipschitz)
            d = q.signed_depth(v, 0.05)
            c = v[np.argmax(d)]
            off0 = v0 - v0.mean(0)
            k = min(1.0, 0.9 * (d.max() - md) / np.linalg.norm(off0, axis=1).max())
            v = c + off0 * k
        if side == "M":
            v = 0.5 * (v + v[perms[i]] * [-1, 1, 1])
        out.append((name, v, f, bone))
        if side == "L":
            mv, mf = bs.mirror_x(v, f)
            out.append((name.replace("_L", "_R", 1), mv, mf, bone.replace(".L", ".R")))
    names: list[str] = []
    vs, fs, pf, bv, n = [], [], [], [], 0
    for name, v, f, bone in out:
        if name not in names:
            names.append(name)
        vs.append(v)
        fs.append(f + n)
        pf.append(np.full(len(f), names.index(name)))
        bv.append(np.full(len(v), rig.index[bone]))
        n += len(v)
    return Skeleton(np.concatenate(vs), np.concatenate(fs).astype(np.int64), np.concatenate(pf).astype(np.int64),
                    names, np.concatenate(bv).astype(np.int64))
