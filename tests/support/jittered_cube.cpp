// Prints the unit cube [0, 1]^3 sampled on a jittered n x n grid per face
// (6 n^2 points, "x y z" per line) for the command-line tests: the points
// come from the tests' own Rng (shapes.h), so the file is the same on every
// platform, unlike awk's rand(), which differs between awk implementations.
// Usage: jittered_cube [N [SEED]] (default 32 and 7).

#include <cstdio>
#include <cstdlib>

#include "shapes.h"

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 32;
  const auto seed = static_cast<std::uint64_t>(argc > 2 ? std::atoll(argv[2]) : 7);
  if (n < 1 || n > 4096) {
    std::fprintf(stderr, "jittered_cube: N must be 1 to 4096\n");
    return 2;
  }
  featline::testing::Rng rng(seed);
  const double h = 1.0 / n;
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        // Each sample within 0.2 cells of its cell's center.
        const double u = (i + 0.5 + 0.4 * (rng.uniform() - 0.5)) * h;
        const double v = (j + 0.5 + 0.4 * (rng.uniform() - 0.5)) * h;
        const double w = f % 2;
        if (f < 2)
          std::printf("%.17g %.17g %.17g\n", w, u, v);
        else if (f < 4)
          std::printf("%.17g %.17g %.17g\n", u, w, v);
        else
          std::printf("%.17g %.17g %.17g\n", u, v, w);
      }
  return 0;
}
