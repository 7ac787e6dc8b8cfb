#pragma once
/// @file context.h
/// The state the steps of the feature recovery (paper Sec. 4) share: the
/// inputs, the derived options, and the per-strip and per-junction work.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <vector>

#include "recover/recovery.h"
#include "featline/types.h"
#include "recover/splines.h"
#include "geometry/quadratic_patch.h"

namespace featline::recover {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

inline Eigen::Vector3d row(const Points& p, std::int32_t i) { return p.row(static_cast<Eigen::Index>(i)).transpose(); }

inline Eigen::Vector3d any_orthogonal(const Eigen::Vector3d& z) {
  const Eigen::Vector3d a = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (a - z * z.dot(a)).normalized();
}

// Weight of a neighbor's vote, decreasing with its distance from the apex (Sec. 4.1).
inline double vote_weight(double dist, double mu) {
  const double r = dist / mu;
  return 1.0 / (1.0 + r * r);
}

inline Eigen::Vector3d project_onto_line(const Eigen::Vector3d& x, const Eigen::Vector3d& point,
                                         const Eigen::Vector3d& dir) {
  return point + dir * dir.dot(x - point);
}

// Per-vertex state of a crease strip.
struct CreaseVertex {
  Eigen::Vector3d smooth = Eigen::Vector3d::Zero();    // p_s
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ();  // d_s
  Eigen::Vector3d frame_x = Eigen::Vector3d::UnitX();
  std::vector<std::int32_t> hood;  // `rings` about the point: the votes, the junctions' votes
  std::vector<std::int32_t> wide;  // the grown fit's neighborhood (empty: the fit is on hood)
  const std::vector<std::int32_t>& fit_hood() const { return wide.empty() ? hood : wide; }
  std::array<Plane, 2> planes;
  bool fitted = false;                           // linear two-plane fit succeeded
  bool near_junction = false;                    // inside a junction's neighborhood: the junction decides
  bool beside_junction = false;                  // ... placed by it and by a wedge fit of its own (hood cut)
  double hood_radius = 0;                        // farthest point of hood from smooth (with the mixture)
  double sigma = 0;                              // noise deviation of its mixture fits, length units
  bool own = true;                               // fitted by itself (an anchor, or between anchors that disagree)
  std::size_t prev_anchor = 0, next_anchor = 0;  // the anchors about it (itself for an anchor)
  bool curved = false;                           // moved onto its curved side patches
  std::array<QuadraticPatch, 2> patch;
};

// Sides of a strip's neighbors: (point, group 0/1, |vote|), sorted by point.
using SideGroups = std::vector<std::tuple<std::int32_t, std::uint8_t, double>>;

struct StripWork {
  bool crease = false;
  SplineFit fit;
  std::vector<CreaseVertex> v;
  SideGroups groups;  // final groups of the neighbors
  std::vector<Eigen::Vector3d> recovered;
  std::vector<char> bridge;  // empty, or per vertex: placed on a split junction's bridge
  // Front and back end at a split junction: the corner the strip ends at.
  bool split_end[2] = {false, false};
  Eigen::Vector3d split_corner[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::size_t grown = 0, widest = 0;  // wedge fits on the wider neighborhoods
  std::size_t restarted = 0;          // wedge fits started again from consensus planes
  std::size_t refined = 0, changed = 0, wedges = 0, failed = 0, curved = 0, interpolated = 0, borrowed = 0;
  std::size_t rejected = 0;  // positions the final guard rejected
  double cost0 = 0, cost1 = 0;
};

// A strip vertex placed by a junction on the line of its two sectors' planes.
struct JunctionVertex {
  std::int32_t strip = 0;
  std::size_t index = 0;  // along the strip
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool bridge = false;     // on the bridge between the two corners of a split junction
  std::size_t sector = 0;  // incident strip i lies between sectors i - 1 and i
  double points = 0;       // points of those two sectors in the junction's fit
};

struct JunctionWork {
  std::int32_t point = -1;
  bool fitted = false;
  Eigen::Vector3d corner = Eigen::Vector3d::Zero();
  std::vector<Plane> planes;
  std::vector<std::int32_t> hood;
  double radius = 0;        // largest distance of a hood point from the junction
  std::vector<int> sector;  // per hood point
  // Incident strips, sorted counterclockwise: (strip, the junction is its front end).
  std::vector<std::pair<std::int32_t, bool>> incident;
  // Strip vertices recovered from the junction's planes.
  std::vector<JunctionVertex> vertices;
  // Two corners merged into this junction: their positions, and per incident
  // strip which of them it ends at (corner = their midpoint, on the bridge).
  bool split = false;
  Eigen::Vector3d ends[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::vector<int> end_of;
  // A crease passing by a corner: incident strips `pass` and pass + 1 are
  // one crease (line = the planes of sectors pass - 1 and pass), which
  // misses the corner; they end at ends[1], the nearest point of that line.
  int pass = -1;
  std::vector<std::int32_t> dropped;  // strips found to be no crease at the corner (spurs)
  bool gaussian = false;              // its residuals look Gaussian: fitted with the mixture
  bool grown = false;                 // fitted on the grow_rings neighborhood
  bool widest = false;                // ... and on to the widest_rings one
  int rounds = 0;
  bool refined = false, changed = false;
  double cost0 = 0, cost1 = 0;
};

// The inputs of recover_features, the options derived from them, and the work.
struct Context {
  Context(const Points& points_in, const NeighborGraph& graph_in, const Eigen::VectorXd& density_in,
          const std::vector<Strip>& strips_in, const std::vector<std::uint8_t>& labels_in,
          const RecoveryOptions& opt_in, int threads_in)
      : points(points_in),
        graph(graph_in),
        density(density_in),
        strips(strips_in),
        labels(labels_in),
        opt(opt_in),
        n(static_cast<std::size_t>(points_in.rows())),
        S(static_cast<std::int64_t>(strips_in.size())),
        threads(threads_in),
        refine(opt_in.refine == RefineMethod::Ceres),
        max_rms(std::max(opt_in.min_plane_rms, opt_in.plane_rms_factor * opt_in.noise)),
        mixture(opt_in.mixture_iterations > 0),
        min_angle(opt_in.min_crease_angle * 3.14159265358979323846 / 180.0),
        work(strips_in.size()),
        strip_junctions(strips_in.size()) {}

  const Points& points;
  const NeighborGraph& graph;
  const Eigen::VectorXd& density;
  const std::vector<Strip>& strips;
  const std::vector<std::uint8_t>& labels;
  const RecoveryOptions& opt;
  const std::size_t n;           // points
  const std::int64_t S;          // strips
  const int threads;             // of the parallel loops
  const bool refine;             // Ceres refinement of the linear fits (Sec. 4.1, 4.2)
  const double max_rms;          // in mu: a side or sector with a larger RMS residual is no plane
  const bool mixture;            // soft groups by the mixture model
  const double min_angle;        // radians: planes closer than this give no line
  std::vector<StripWork> work;   // per strip
  std::vector<JunctionWork> jw;  // per junction, by point
  // Per strip: the junctions at its ends, as (junction, center, radius).
  std::vector<std::vector<std::tuple<std::size_t, Eigen::Vector3d, double>>> strip_junctions;

  // The density at point p, 1 where it is not positive.
  double mu_at(std::int32_t p) const { return density[p] > 0 ? density[p] : 1.0; }
};

}  // namespace featline::recover
