// libFuzzer target: the OBJ reader (read_point_cloud, Format::Obj).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  featline::fuzz::read_both_ways(std::string_view(reinterpret_cast<const char*>(data), size), featline::Format::Obj);
  return 0;
}
