// Benchmark driver (never shipped): CGAL Ridges_3 on an OFF mesh, timed per stage.
//   ridges mesh.off [rings=3] [degree=4]
// Per vertex: the points of its `rings` topological rings, a degree-`degree` jet fit
// (Monge_via_jet_fitting, Monge degree 4), oriented by the area-weighted vertex normal; then the
// Ridge_approximation of the max and min ridges (Ridge_order_3). Prints one JSON line.
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Monge_via_jet_fitting.h>
#include <CGAL/Ridges.h>
#include <CGAL/Polygon_mesh_processing/compute_normal.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

typedef CGAL::Simple_cartesian<double> K;
typedef K::Point_3 Point;
typedef K::Vector_3 Vector;
typedef CGAL::Surface_mesh<Point> Mesh;
typedef Mesh::Vertex_index Vertex;
typedef CGAL::Monge_via_jet_fitting<K> Fitter;
typedef Mesh::Property_map<Vertex, double> FTMap;
typedef Mesh::Property_map<Vertex, Vector> VecMap;

static double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int main(int argc, char** argv) {
  if (argc < 2) { std::fprintf(stderr, "usage: ridges mesh.off [rings] [degree]\n"); return 2; }
  const int rings = argc > 2 ? std::atoi(argv[2]) : 3;
  const int degree = argc > 3 ? std::atoi(argv[3]) : 4;
  Mesh m;
  std::ifstream in(argv[1]);
  if (!in || !(in >> m)) { std::fprintf(stderr, "cannot read %s\n", argv[1]); return 1; }
  const double t0 = now();
  auto vn = m.add_property_map<Vertex, Vector>("v:n", Vector(0, 0, 0)).first;
  CGAL::Polygon_mesh_processing::compute_vertex_normals(m, vn);
  FTMap k1 = m.add_property_map<Vertex, double>("v:k1", 0).first, k2 = m.add_property_map<Vertex, double>("v:k2", 0).first;
  FTMap b0 = m.add_property_map<Vertex, double>("v:b0", 0).first, b3 = m.add_property_map<Vertex, double>("v:b3", 0).first;
  FTMap P1 = m.add_property_map<Vertex, double>("v:P1", 0).first, P2 = m.add_property_map<Vertex, double>("v:P2", 0).first;
  VecMap d1 = m.add_property_map<Vertex, Vector>("v:d1", Vector(0, 0, 0)).first;
  VecMap d2 = m.add_property_map<Vertex, Vector>("v:d2", Vector(0, 0, 0)).first;
  std::vector<int> mark(m.number_of_vertices(), -1);
  std::vector<Vertex> ring, next;
  std::vector<Point> pts;
  const std::size_t need = (degree + 1) * (degree + 2) / 2;
  std::size_t fitted = 0;
  for (Vertex v : m.vertices()) {
    ring.assign(1, v);
    pts.assign(1, m.point(v));
    mark[v] = int(v);
    for (int r = 0; r < rings; ++r) {  // breadth-first, one ring at a time
      next.clear();
      for (Vertex u : ring)
        for (Vertex w : CGAL::vertices_around_target(m.halfedge(u), m))
          if (mark[w] != int(v)) { mark[w] = int(v); next.push_back(w); pts.push_back(m.point(w)); }
      ring.swap(next);
    }
    if (pts.size() < need) continue;
    Fitter fit;
    Fitter::Monge_form f = fit(pts.begin(), pts.end(), degree, 4);
    f.comply_wrt_given_normal(vn[v]);
    const std::vector<double>& c = f.coefficients();
    const double a = c[0], b = c[1], gap = a - b;
    k1[v] = a; k2[v] = b; b0[v] = c[2]; b3[v] = c[5];
    P1[v] = gap != 0 ? 3 * c[3] * c[3] / gap + c[6] - 3 * a * a * a : 0;
    P2[v] = gap != 0 ? -3 * c[4] * c[4] / gap + c[10] - 3 * b * b * b : 0;
    d1[v] = f.maximal_principal_direction(); d2[v] = f.minimal_principal_direction();
    ++fitted;
  }
  const double t1 = now();
  std::vector<CGAL::Ridge_line<Mesh>*> lines;
  CGAL::compute_max_ridges(m, k1, k2, b0, b3, d1, d2, P1, P2, std::back_inserter(lines), CGAL::Ridge_order_3);
  CGAL::compute_min_ridges(m, k1, k2, b0, b3, d1, d2, P1, P2, std::back_inserter(lines), CGAL::Ridge_order_3);
  const double t2 = now();
  std::printf("{\"vertices\": %zu, \"fitted\": %zu, \"fit_s\": %.4f, \"ridges_s\": %.4f, \"total_s\": %.4f, \"lines\": %zu}\n",
              std::size_t(m.number_of_vertices()), fitted, t1 - t0, t2 - t1, t2 - t0, lines.size());
  for (auto* l : lines) delete l;
  return 0;
}
