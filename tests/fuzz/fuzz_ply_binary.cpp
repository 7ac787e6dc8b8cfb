// libFuzzer target: the binary PLY reader (read_point_cloud, Format::Ply). The
// format line is forced to binary (little or big endian, as the input says).

#include <cstddef>
#include <cstdint>

#include "fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  featline::fuzz::read_both_ways(featline::fuzz::with_ply_format(data, size, true), featline::Format::Ply);
  return 0;
}
