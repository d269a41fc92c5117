#include "common/startup_marks.hpp"

#include <time.h>

#include <algorithm>

#include <fmt/format.h>

namespace qvsim::services {

double monotonic_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void mark_once(StartupMarks& marks, std::string_view name) { marks.try_emplace(std::string(name), monotonic_s()); }

void mark_matched(StartupMarks& marks, std::string_view what, std::uint32_t matched, std::uint32_t wanted) {
  for (std::uint32_t k = 1; k <= std::min(matched, wanted); ++k) {
    mark_once(marks, fmt::format("{} {}/{}", what, k, wanted));
  }
}

}  // namespace qvsim::services
