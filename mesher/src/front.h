#pragma once
// The advancing front of the mesher (Sec. 5.1). The front is a set of
// loops of nodes, each loop oriented with the unmeshed surface on its left
// (seen from outside, along the surface normal). The node with the smallest
// front angle is served first: below 75 degrees its two neighbors are
// joined (an ear); otherwise the edge to its successor grows a triangle, to
// a nearby front vertex when one fits, else to a new vertex projected onto
// a local quadratic patch of the points.

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "common.h"
#include "featline/mesher/mesher.h"
#include "surface.h"
#include "walks.h"

namespace featline::mesher::detail {

// A node of a front loop: a mesh vertex, the normal of its face there, and
// its place in the queue (version) and the loop (prev, next).
struct Node {
  std::int32_t v = -1;
  Vec3 n = Vec3::UnitZ();  // normal of the node's face at its vertex
  std::int32_t face = -1;
  std::int32_t prev = -1, next = -1;
  int version = 0;
  int failures = 0;
  bool alive = true;
};

class Front {
 public:
  Front(Surface& surface, const MeshOptions& opt, double mu) : s_(surface), opt_(opt), mu_(mu) {
    cell_ = 2.0 * (opt.edge > 0 ? opt.edge : opt.max_edge * mu);
  }

  // Target edge length at curvature k where the points scatter by rms
  // about their patch: the chordal error bound, but never finer than the
  // noise (resolving the noise is no use).
  double size_for(double k, double rms = 0.0) const;

  // A mesh vertex at x with normal n, target edge length h, on face `face`.
  std::int32_t add_vertex(const Vec3& x, const Vec3& n, double h, std::int32_t face = -1);

  // The last vertex added leaves again (a triangle to it was refused).
  void drop_last_vertex();

  // A front node at vertex v (with the vertex's normal, or n on face `face`).
  std::int32_t add_node(std::int32_t v) { return add_node(v, N[static_cast<std::size_t>(v)], -1); }
  std::int32_t add_node(std::int32_t v, const Vec3& n, std::int32_t face);

  // A seed triangle, projected onto the surface at `at` (normal along
  // `outward`) over the points of face `face` (-1: all), and its front
  // loop: the first front without features, and a new front in a part of
  // the surface the others did not reach (cover.h). False, with nothing
  // added, when the patches fail there or the triangle would overlap the
  // mesh, a front or a feature line.
  bool seed(const Vec3& at, const Vec3& outward, std::int32_t face = -1);

  // The feature vertices and the walks around the faces as the first
  // fronts (the faces on their left); feature edges only ever join
  // triangles as front edges.
  void start(const detail::FaceWalks& fw);

  // Closes the loops left open with at most `max_nodes` nodes by ears,
  // sharpest valid ear first; returns how many it closed.
  std::size_t fill_holes(int max_nodes);

  // Serves the nodes, smallest front angle first, until the fronts close or
  // the mesh has `max_triangles`; a node that fails goes back behind the
  // others, and leaves the queue after its fourth failure.
  void run(std::size_t max_triangles);

  // Tangential relaxation (Sec. 5.1): every vertex from `first_free` on
  // moves halfway to the centroid of its ring, within its tangent plane,
  // back onto its face's patch; a move that would make the smallest angle
  // of its triangles smaller or turn one of them is not made.
  void relax(int sweeps, std::size_t first_free);

  const std::unordered_set<std::uint64_t>& feature_edges() const { return feature_edges_; }

  std::vector<Vec3> V, N;
  std::vector<std::int32_t> F;  // face of each vertex (-1: feature vertex or no faces)
  std::vector<double> H;
  Triangles T;
  std::size_t closed_fronts = 0;
  bool capped = false;

 private:
  int triangles_on(std::int32_t a, std::int32_t b) const {
    const auto it = edge_count_.find(edge_key(a, b));
    return it == edge_count_.end() ? 0 : it->second;
  }
  // The triangle (a, b, c) into the mesh, its edge counts and its grid cell.
  void add_triangle(std::int32_t a, std::int32_t b, std::int32_t c);

  std::int32_t vert(std::int32_t node) const { return nodes_[static_cast<std::size_t>(node)].v; }
  const Vec3& nn(std::int32_t node) const { return nodes_[static_cast<std::size_t>(node)].n; }
  const Vec3& pos(std::int32_t node) const { return V[static_cast<std::size_t>(vert(node))]; }

  void link(std::int32_t a, std::int32_t b) {
    nodes_[static_cast<std::size_t>(a)].next = b;
    nodes_[static_cast<std::size_t>(b)].prev = a;
  }

  // Node a leaves the front.
  void kill(std::int32_t a);

  std::int64_t key(const Vec3& x) const {
    const auto c = [&](double t) { return static_cast<std::int64_t>(std::floor(t / cell_)) & 0x1fffff; };
    return (c(x.x()) << 42) | (c(x.y()) << 21) | c(x.z());
  }

  // Live nodes whose vertex lies within r of x (r <= cell), in id order.
  std::vector<std::int32_t> nodes_near(const Vec3& x, double r) const;

  // Is a mesh vertex other than a and b within r of x?
  bool vertex_near(const Vec3& x, double r, std::int32_t a, std::int32_t b) const;

  // Front angle at node i, on its unmeshed side, in [0, 2 pi).
  double angle(std::int32_t i) const;

  // Node i (again) in the queue by its current front angle.
  void push(std::int32_t i);

  // May the triangle (a, b, c) (vertex ids, counterclockwise about the
  // surface) join the mesh? Its edges must not cross a front edge and no
  // front vertex may lie inside it, in its own plane; `existing` lists the
  // edges that are front edges already (not tested).
  bool valid(std::int32_t a, std::int32_t b, std::int32_t c, const Vec3& na, const Vec3& nb, const Vec3& nc,
             std::initializer_list<std::pair<std::int32_t, std::int32_t>> existing, bool last = false) const;

  // Feature edges with an end or their midpoint in a cell next to x's.
  std::vector<std::size_t> features_near(const Vec3& x) const;

  // Ear at node i: the triangle (prev, i, next); i leaves the front.
  bool try_ear(std::int32_t i);

  // The front edge i -> next grows a triangle.
  bool try_grow(std::int32_t i);

  Surface& s_;
  const MeshOptions& opt_;
  double mu_;
  double cell_;
  std::vector<Node> nodes_;
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> grid_;   // live front nodes by cell
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> vgrid_;  // all mesh vertices by cell
  std::unordered_map<std::uint64_t, int> edge_count_;                  // triangles per mesh edge
  std::unordered_set<std::uint64_t> feature_edges_;                    // edges on the feature lines
  std::vector<std::array<std::int32_t, 2>> fedges_;                    // the feature edges
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> tgrid_;  // triangles by the cell of their centroid
  std::unordered_map<std::int64_t, std::vector<std::size_t>> fgrid_;   // feature edges by cell
  bool filling_ = false;                                               // closing holes: looser shape tests
  std::priority_queue<std::tuple<double, std::int32_t, int>> queue_;
};

}  // namespace featline::mesher::detail
