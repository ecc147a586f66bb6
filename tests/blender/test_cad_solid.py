"""A CAD-like solid built with Blender's own tools (a box with a chamfered edge and a cylindrical
boss joined by the exact Boolean), extracted with the default options: exactly its creases."""

import bpy

import bmesh
import numpy as np
import pytest
from helpers import curve_attr, mesh_object


def cad_solid(subdivisions: int = 3) -> bpy.types.Object:
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=1.0)
    bmesh.ops.scale(bm, vec=(2.0, 2.0, 1.0), verts=bm.verts)
    edge = next(e for e in bm.edges if all(v.co.z > 0.4 and v.co.x > 0.9 for v in e.verts))
    bmesh.ops.bevel(bm, geom=[edge, *edge.verts], offset=0.25, segments=1, affect="EDGES", profile=0.5)
    me = bpy.data.meshes.new("Part")
    bm.to_mesh(me)
    bm.free()
    part = bpy.data.objects.new("Part", me)
    bpy.context.scene.collection.objects.link(part)
    bm = bmesh.new()
    bmesh.ops.create_cone(bm, cap_ends=True, segments=48, radius1=0.45, radius2=0.45, depth=0.6)
    bmesh.ops.translate(bm, vec=(-0.3, 0.1, 0.6), verts=bm.verts)
    me2 = bpy.data.meshes.new("Boss")
    bm.to_mesh(me2)
    bm.free()
    boss = bpy.data.objects.new("Boss", me2)
    bpy.context.scene.collection.objects.link(boss)
    mod = part.modifiers.new("Union", "BOOLEAN")
    mod.operation, mod.object, mod.solver = "UNION", boss, "EXACT"
    bpy.context.view_layer.objects.active = part
    bpy.ops.object.modifier_apply(modifier="Union")
    bpy.data.objects.remove(boss)
    bm = bmesh.new()  # an irregular fine tessellation, as CAD exports have; flat faces stay flat
    bm.from_mesh(part.data)
    bmesh.ops.triangulate(bm, faces=bm.faces)
    for _ in range(subdivisions):
        bmesh.ops.subdivide_edges(bm, edges=bm.edges, cuts=1, use_grid_fill=True)
        bmesh.ops.triangulate(bm, faces=bm.faces)
    bm.to_mesh(part.data)
    bm.free()
    part.select_set(True)
    return part


def edges_and_angles(me):
    """(k, 2) sorted vertex pairs, (k,) dihedral angle (degrees), (k,) convex, from Blender's data."""
    bm = bmesh.new()
    bm.from_mesh(me)
    E, ang, convex = [], [], []
    for e in bm.edges:
        if len(e.link_faces) != 2:
            continue
        a, b = sorted(v.index for v in e.verts)
        E.append((a, b))
        ang.append(np.degrees(e.calc_face_angle()))
        convex.append(e.is_convex)
    bm.free()
    return np.array(E), np.array(ang), np.array(convex)


def test_a_cad_solid_gives_exactly_its_creases():
    part = cad_solid()
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    cv = bpy.data.objects["Part Features"].data
    crease = curve_attr(cv, "crest_crease", dtype=bool)
    assert crease.all() and len(crease) > 10  # no smooth line anywhere: not on the cylinder, not on the flats
    E, ang, convex = edges_and_angles(part.data)
    sharp = ang > 35.0
    assert sharp.sum() > 100 and (ang[~sharp] < 12).all()  # the part: 90/45/135-degree creases, 7.5-degree facets
    offs = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    ab, t = curve_attr(cv, "crest_edge", 2, np.int32), curve_attr(cv, "crest_t")
    vid = np.where(t == 0, ab[:, 0], ab[:, 1])
    kinds = curve_attr(cv, "crest_kind", dtype=np.int8)
    cyclic = curve_attr(cv, "cyclic", dtype=bool)
    n = len(part.data.vertices)
    keys = E[:, 0] * n + E[:, 1]
    order = np.argsort(keys)
    on = np.zeros(len(E), bool)
    for c in range(len(offs) - 1):
        v = vid[offs[c]:offs[c + 1]]
        pairs = np.sort(np.stack([v[:-1], v[1:]], 1), 1)
        if cyclic[c]:
            pairs = np.vstack([pairs, np.sort([v[-1], v[0]])])
        pos = order[np.searchsorted(keys[order], pairs @ [n, 1])]
        assert np.array_equal(keys[pos], pairs @ [n, 1])  # consecutive points: one mesh edge apart
        assert sharp[pos].all()  # every crease line runs on sharp edges only
        assert (convex[pos] == (kinds[c] == 0)).all()  # convex: ridge, concave: valley
        on[pos] = True
    assert on[sharp].all()  # and every sharp edge is on a line
    # the boss: a closed convex rim on top, a closed concave ring where it meets the box
    assert sorted(zip(kinds[cyclic].tolist(), cyclic[cyclic].tolist(), strict=True)) == [(0, True), (1, True)]


@pytest.mark.parametrize("subdivisions", [1, 2, 4, 5])
def test_other_tessellations_of_the_solid(subdivisions, capsys):
    """Coarse or fine: at 5 subdivisions (106k vertices) the 48 facets of the boss are 6 h wide,
    the fits resolve each 7.5-degree facet edge, and 53 smooth lines ran along them."""
    cad_solid(subdivisions)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    cv = bpy.data.objects["Part Features"].data
    crease = curve_attr(cv, "crest_crease", dtype=bool)
    assert crease.all() and len(crease) == 17, len(crease)
    if subdivisions == 5:
        assert "followed the facets of curved faces left out" in capsys.readouterr().out


def test_the_crease_gap_option_bridges_a_rounded_ridge(capsys):
    """Crease Gap (redo panel): a roof ridge rounded below the crease angle over three vertices
    is one crease line with the default gap, two pieces with a gap of 0."""
    from samples.shapes import rounded_roof

    V, F = rounded_roof()
    ob = mesh_object("Roof", V, F)
    counts = []
    for gap in (5.0, 0.0):
        assert bpy.ops.mesh.crestline_extract(creases="on", crease_gap=gap) == {"FINISHED"}
        cv = bpy.data.objects["Roof Features"].data
        counts.append(int(curve_attr(cv, "crest_crease", dtype=bool).sum()))
        bpy.context.view_layer.objects.active = ob
        report = capsys.readouterr().out
        assert ("gaps bridged over 2 less sharp edges" in report) == (gap > 0), report
    assert counts == [1, 2], counts
