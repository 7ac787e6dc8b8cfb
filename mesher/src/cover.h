#pragma once
// New fronts where the fronts did not reach. Sec. 5.1 grows the mesh from
// one front; a cloud of several pieces, a region behind a scan hole, or a
// face whose feature walk did not close (a border strip) is left out by
// it. After the fronts stop, the points farther from every mesh vertex
// than that vertex's target edge length (and 2 mu) are uncovered; each
// connected group of them large enough for a patch fit gets a seed
// triangle at its innermost point, and the fronts run again, until no
// group takes a seed.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common.h"
#include "featline/mesher/mesher.h"
#include "front.h"
#include "surface.h"

namespace featline::mesher::detail {

// Seeds and runs fronts until the uncovered groups of `points` are all
// meshed or refuse a seed. `normals` (N x 3 or empty, zero rows unknown)
// orient a seed away from any mesh; `point_face` (or null) puts a seed on
// its point's face (-1: fitted to all points); no seed sits on a point of
// the feature pattern (`labels`, LabelBits, or null). Returns the seeds
// that took.
std::size_t cover(Front& front, Surface& surface, const Points& points, const Points& normals,
                  const std::vector<std::int32_t>* point_face, const std::vector<std::uint8_t>* labels,
                  const MeshOptions& opt, std::size_t max_triangles);

}  // namespace featline::mesher::detail
