#pragma once
// The in-process backend: every Bus of the same domain id in this process shares one hub, and a
// write delivers synchronously, on the writer's thread, to every matched reader (all services in
// one process: tests and fast Monte Carlo). Lossless and in order; keep_last depth and keep_all
// limits apply in each reader's queue, transient_local replays a writer's last samples to a
// reader that joins later. No deadline or liveliness monitoring (those counters stay 0).
#include <memory>

#include "bus/backend.hpp"

namespace qvsim::bus {

std::shared_ptr<detail::Backend> make_inproc_backend(const BusConfig& config);

}  // namespace qvsim::bus
