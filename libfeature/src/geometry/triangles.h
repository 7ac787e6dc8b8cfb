#pragma once
/// @file triangles.h
/// Triangle soups as point-id triples (the Delaunay-filtered triangles, the
/// mesher's output) and their consistent orientation.

#include <array>
#include <cstdint>
#include <vector>

namespace featline {

/// Triangles as point ids.
using Triangles = std::vector<std::array<std::int32_t, 3>>;

/// Orients `triangles` consistently across every edge shared by exactly two
/// of them: breadth-first from the lowest unvisited triangle of each
/// connected part (which keeps its orientation), each neighbor flipped when
/// it traverses the shared edge the same way. Edges of one or of three and
/// more triangles do not constrain. Deterministic; O(T log T).
void orient_consistently(Triangles& triangles);

}  // namespace featline
