import numpy as np
import pytest

from core.errors import (
    DegenerateFaceError,
    EmptyInputError,
    IndexRangeError,
    InputError,
    MeshError,
    NonFiniteError,
)
from core.mesh import prepare_mesh, triangulate_polygons
from samples import shapes

SQUARE = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)


def test_triangulate_polygons_fans_a_quad_and_a_pentagon():
    F, src = triangulate_polygons([0, 1, 2, 3, 4, 5, 6, 7, 8], [4, 5])
    assert F.tolist() == [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7], [4, 7, 8]]
    assert src.tolist() == [0, 0, 1, 1, 1]


def test_prepare_mesh_two_triangles_topology():
    m = prepare_mesh(SQUARE, [[0, 1, 2], [0, 2, 3]])
    assert m.E.tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
    diag = m.E.tolist().index([0, 2])
    assert sorted(m.edge_faces[diag].tolist()) == [0, 1]
    assert (m.edge_faces[:, 1] == -1).sum() == 4  # the four boundary edges
    assert m.h == pytest.approx((4 + 2**0.5) / 5)


def test_prepare_mesh_accepts_quads_and_polygon_lists():
    a = prepare_mesh(SQUARE, np.array([[0, 1, 2, 3]]))
    b = prepare_mesh(SQUARE, [[0, 1, 2, 3]])
    assert a.F.tolist() == b.F.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_degenerate_faces_are_dropped_with_a_warning():
    V = np.vstack([SQUARE, [[2, 0, 0]]])
    m = prepare_mesh(V, [[0, 1, 2], [0, 2, 3], [1, 1, 2], [0, 1, 4]])  # repeated corner, collinear
    assert len(m.F) == 2 and m.n_dropped_faces == 2
    assert any("zero area" in w for w in m.warnings)


def test_all_degenerate_raises():
    with pytest.raises(DegenerateFaceError, match="zero area"):
        prepare_mesh(SQUARE, [[0, 0, 1], [1, 1, 2]])


def test_non_manifold_edges_are_reported_and_become_boundaries():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    m = prepare_mesh(V, [[0, 1, 2], [1, 0, 3], [0, 1, 4]])  # edge (0, 1) has three faces
    assert m.n_nonmanifold_edges == 1
    e01 = m.E.tolist().index([0, 1])
    assert m.edge_faces[e01].tolist() == [-1, -1]
    assert any("non-manifold" in w for w in m.warnings)


def test_unreferenced_vertices_are_counted():
    m = prepare_mesh(np.vstack([SQUARE, [[5, 5, 5]]]), [[0, 1, 2]])
    assert m.n_unreferenced == 2 and m.bbox_size == pytest.approx(1.0)


@pytest.mark.parametrize(
    "V, F, error, msg",
    [
        (np.zeros((0, 3)), [[0, 1, 2]], EmptyInputError, "no vertices"),
        (SQUARE, [[0, 1, 7]], IndexRangeError, "outside the 4 vertices"),
        (SQUARE, [[0, -1, 2]], IndexRangeError, "outside"),
        (np.array([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]], NonFiniteError, "non-finite"),
        (SQUARE, np.array([[0, 1, 2.5]]), InputError, "must be integers"),
        (SQUARE, np.zeros((0, 3), int), MeshError, "no faces"),
    ],
)
def test_bad_input_raises_a_named_error(V, F, error, msg):
    with pytest.raises(error, match=msg):
        prepare_mesh(V, F)


def test_polygons_as_blender_stores_them_equal_the_list_form_and_are_checked():
    from core import Polygons

    V, F = shapes.ellipsoid(400)
    quads = [list(F[i]) + [F[i + 1][2]] for i in range(0, 40, 2)]  # some 4-corner polygons
    polys = quads + [list(f) for f in F[40:]]
    sizes = np.array([len(p) for p in polys])
    P = Polygons(np.concatenate(polys), sizes)
    a, b = prepare_mesh(V, polys), prepare_mesh(V, P)
    assert np.array_equal(a.F, b.F) and np.array_equal(a.tri_source, b.tri_source)
    assert a.n_input_polygons == b.n_input_polygons == len(polys)
    with pytest.raises(InputError, match="fewer than 3 corners"):
        prepare_mesh(V, Polygons(np.arange(5), np.array([3, 2])))
    with pytest.raises(InputError, match="add up to 6 corners, but there are 5"):
        prepare_mesh(V, Polygons(np.arange(5), np.array([3, 3])))
    with pytest.raises(IndexRangeError):
        prepare_mesh(V, Polygons(np.array([0, 1, 10**6]), np.array([3])))
