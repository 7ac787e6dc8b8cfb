#pragma once
/// @file featline.h
/// The public surface of libfeature in one include: the basic types, feature
/// extraction and its options (Sec. 2-4), the result, reading and writing,
/// the recovered lines resampled by arc length, and the enrichment of a
/// result (Sec. 5.2).

#include "featline/enrich.h"
#include "featline/extract.h"
#include "featline/feature_lines.h"
#include "featline/io.h"
#include "featline/result.h"
#include "featline/types.h"
