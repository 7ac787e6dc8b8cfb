#include <sstream>

#include "featline/types.h"

namespace featline::detail {

void check_failed(const char* file, int line, const std::string& msg) {
  std::ostringstream os;
  os << file << ':' << line << ": " << msg;
  throw std::invalid_argument(os.str());
}

}  // namespace featline::detail
