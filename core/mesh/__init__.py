"""Meshes in: preparation and the operators every later stage builds on.

Enters: vertex positions and polygons (Blender's loop arrays, (m, 3) triangles, (m, 4) quads or
a list of polygons). Leaves: a clean indexed triangle mesh with its edge topology
(``prepare.TriMesh``: degenerate faces dropped, non-manifold edges treated as boundaries),
per-element quantities and index sets (``elements``), the uniform and cotangent Laplacians
(``laplacian``; Pinkall & Polthier 1993, Meyer et al. 2003) and the ring neighbourhoods of the
jet fits (``neighbours``).
"""

from .elements import (
    chain_edges,
    corner_angles,
    face_cross_products,
    face_edges,
    face_normal_dots,
    face_normal_dots_t,
    face_normals_areas,
    grow_rings,
    interior_vertices,
    submesh,
    vertex_adjacency,
    vertices_of,
)
from .prepare import TriMesh, prepare_mesh, triangulate_polygons

__all__ = ["TriMesh", "prepare_mesh", "triangulate_polygons", "corner_angles", "face_cross_products",
           "face_normal_dots", "face_normal_dots_t", "face_normals_areas", "face_edges",
           "chain_edges", "vertices_of", "interior_vertices", "submesh", "grow_rings", "vertex_adjacency"]
