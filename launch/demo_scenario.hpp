#pragma once
// scenarios/demo.yaml as compiled into qvsim (the default scenario of `qvsim run`).
#include <string_view>

namespace qvsim::launch {

std::string_view demo_scenario_text();

}  // namespace qvsim::launch
