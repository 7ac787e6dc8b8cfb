// libFuzzer target: the ascii PLY reader (read_point_cloud, Format::Ply). The
// format line is forced to ascii.

#include <cstddef>
#include <cstdint>

#include "fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  featline::fuzz::read_both_ways(featline::fuzz::with_ply_format(data, size, false), featline::Format::Ply);
  return 0;
}
