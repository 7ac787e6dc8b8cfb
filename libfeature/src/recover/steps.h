#pragma once
/// @file steps.h
/// The steps of the feature recovery (paper Sec. 4) in the order
/// recover_features runs them, and the helpers they share. Each step reads
/// and writes the Context; the parallel ones split their loop over strips
/// or junctions, each iteration writing only its own strip's or junction's
/// work, so results do not depend on the threads.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "detect/neighborhoods.h"
#include "recover/refine.h"
#include "recover/context.h"
#include "recover/corners.h"

namespace featline::recover {

// --- Splines and neighborhoods (neighborhoods.cpp) ---------------------------
void fit_strip_splines(Context& ctx);
void find_junctions(Context& ctx);
// ctx.strip_junctions from the junctions' incident strips.
void index_strip_junctions(Context& ctx);
void collect_vertex_hoods(Context& ctx);
// A vertex is left to a junction inside its neighborhood (of a fitted
// junction only, with fitted_only). With the mixture fits, whose background
// term drops a third face's points, only where the point's own
// neighborhood reaches the junction.
void mark_near_junctions(Context& ctx, bool fitted_only);
// After the junction fits: the vertices about a junction whose fit was
// rejected, or on a spur it dropped, are fitted like any other crease
// vertex; those a junction places get a cut neighborhood of their own.
void release_junction_vertices(Context& ctx);

// --- Junctions (junctions.cpp, junction_models.cpp, Sec. 4.2) ----------------
void fit_junctions(Context& ctx);
// The vertices of incident strip i inside the junction's neighborhood
// (center pc), from the junction outward.
std::vector<std::size_t> near_vertices(const Context& ctx, const JunctionWork& jn, const Eigen::Vector3d& pc,
                                       std::size_t i);
// Regrouping passes, then the mixture, of a junction's k planes `pls` and
// groups `grs` on `hood`: the noise deviation and whether the residuals
// are Gaussian-like.
void settle_junction(const Context& ctx, const std::vector<std::int32_t>& hood, std::size_t k, double mu,
                     std::vector<Plane>& pls, std::vector<std::vector<std::int32_t>>& grs, double& sigma, bool& gauss);
// Each incident strip is a crease between its two sectors' planes.
bool sectors_meet(const Context& ctx, const std::vector<Plane>& pls);
// The nearest point to x of a strip's line at a corner: the ray from the
// corner `from` along +-dir (the sign pointing along `away`, into the
// strip), or, given a split junction's two corners `bridge`, of the bridge
// between them where that is nearer (*on_bridge says which).
Eigen::Vector3d nearest_on_corner_lines(const Eigen::Vector3d& x, const Eigen::Vector3d& from,
                                        const Eigen::Vector3d& dir, const Eigen::Vector3d& away,
                                        const Eigen::Vector3d* bridge, bool* on_bridge);
// Two corners merged into one junction of 4 strips (jn.split, jn.ends).
void split_junction(const Context& ctx, JunctionWork& jn, const Eigen::Vector3d& pc, double corner_move,
                    const std::vector<Eigen::Vector3d>& dirs);
// A crease passing by a corner, merged with it into one junction (jn.pass).
void find_passing_crease(const Context& ctx, JunctionWork& jn, const Eigen::Vector3d& pc, double mu, double jsigma,
                         double corner_move, const std::vector<Eigen::Vector3d>& dirs);

// --- Consensus restarts (consensus_restart.cpp) -------------------------------
// A junction of 4 or more strips fitted again from its sectors' consensus
// planes, kept where it explains the neighborhood better.
void restart_junction(const Context& ctx, JunctionWork& jn, double mu,
                      const std::vector<std::vector<std::int32_t>>& sectors,
                      std::vector<std::vector<std::int32_t>>& groups, double& jsigma, bool& gaussian);

// --- Wedge fits (wedge_fits.cpp, Sec. 4.1) -----------------------------------
// Per-thread buffers of the wedge fits.
struct WedgeScratch {
  explicit WedgeScratch(std::size_t num_vertices) : rings(num_vertices) {}
  std::array<std::vector<std::int32_t>, 2> side, wide_side;
  std::vector<std::vector<double>> mix, mix_weights;
  std::vector<std::vector<std::int32_t>> mix_groups;
  RingCollector rings;
  std::vector<std::int32_t> wide;
};
// The sides of every crease vertex's neighbors by the votes of the wedge
// fits in the normal planes along the strip.
void group_by_votes(Context& ctx);
// The two-plane fits and the projection onto their line (robust: the Ceres
// refinement of the linear fits).
void fit_wedges(Context& ctx, bool robust);
// The line of planes as the projection of point p onto it; false where
// the planes give none or p would move more than max_move.
bool planes_line_point(const Context& ctx, const std::array<Plane, 2>& planes, const Eigen::Vector3d& near,
                       std::int32_t p, Eigen::Vector3d& r, Eigen::Vector3d& dir);
// Planes that place point p of vertex cv on their line, within max_move.
bool gives_line(const Context& ctx, const CreaseVertex& cv, std::int32_t p, const std::array<Plane, 2>& planes);
// planes_line_point of a fitted vertex's planes.
bool line_point(const Context& ctx, const CreaseVertex& cv, std::int32_t p, Eigen::Vector3d& r, Eigen::Vector3d& dir);
// Regroupings and the mixture of a wedge from `planes`, and each side's RMS
// residual; false where a side is no plane (curved, or a third face).
bool settle_wedge(const Context& ctx, const CreaseVertex& cv, double mu, WedgeScratch& sc, std::array<Plane, 2>& planes,
                  double& sigma, double& rms0, double& rms1);
// A wedge fit whose votes' groups gave no line, started again from
// consensus planes (vertex i of strip w, point p).
void restart_wedge(const Context& ctx, StripWork& w, std::size_t i, std::int32_t p, double mu, WedgeScratch& sc,
                   double& rms0, double& rms1);

// --- Refinement (refinement.cpp, Ceres) --------------------------------------
// Refines a junction's planes and corner (Sec. 4.2) where the linear
// planes nearly meet in one point.
void refine_junction(const Context& ctx, JunctionWork& jn, const Eigen::Vector3d& pc, double mu, double jsigma,
                     bool gaussian, const std::vector<std::int32_t>& fit_hood,
                     const std::vector<std::vector<std::int32_t>>& groups, double corner_move);
// Refines a fitted wedge's planes (Sec. 4.1).
void refine_vertex(const Context& ctx, StripWork& w, CreaseVertex& cv, std::int32_t p, double mu, WedgeScratch& sc);

// --- Curved sides (curved_sides.cpp) ------------------------------------------
void fit_curved_sides(Context& ctx);

// --- Gathering (gather.cpp) and line smoothing (smooth_lines.cpp) ------------
// The final sides: each neighbor's nearer plane of the fits around it.
void vote_final_sides(Context& ctx);
// Where the junctions end up, and the final position of a strip vertex.
struct JunctionPlaces {
  std::unordered_map<std::int32_t, std::size_t> index;  // junction point -> junction
  std::vector<Eigen::Vector3d> position;                // per junction
  // A strip vertex's final position: a junction's corner, else its recovered point.
  Eigen::Vector3d final_position(const Context& ctx, const StripWork& w, const Strip& strip, std::size_t i) const;
};
// Sides and sectors of the points, the junctions' corners and the strip
// vertices the junctions place.
JunctionPlaces gather_junctions(Context& ctx, RecoveryResult& out);
void smooth_lines(Context& ctx, const JunctionPlaces& places);
// The final guard (guard.cpp): recovered corners and strip vertices far
// from their detected points, or far off their neighbors' line along the
// strip, fall back to a safe position (RecoveryStats::rejected,
// corners_rejected).
void guard_positions(Context& ctx, JunctionPlaces& places, RecoveryResult& out);
// The recovered lines and the statistics.
void gather_lines(Context& ctx, const JunctionPlaces& places, RecoveryResult& out);

}  // namespace featline::recover
