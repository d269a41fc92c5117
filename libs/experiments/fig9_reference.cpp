#include "experiments/fig9_reference.hpp"

#include <array>
#include <cmath>

namespace qvsim::experiments {
namespace {

using F = FilterId;
constexpr int kAll = kFig9ReferenceRuns;

// As printed in mekf_spec §9.1 ("div (20)": rms -1 with 20 diverged; "–": nees 0).
constexpr std::array kTable = {
    Fig9Reference{F::ekf_eu, 0.1, 1.0458, 0, 1.8e3},   Fig9Reference{F::ekf_eu, 0.5, -1, kAll},
    Fig9Reference{F::ekf_eu, 1, -1, kAll},             Fig9Reference{F::ekf_eu, 2, -1, kAll},
    Fig9Reference{F::ekf_eu, 5, -1, kAll},             Fig9Reference{F::ekf_eu, 10, -1, kAll},
    Fig9Reference{F::ekf_eu, 20, -1, kAll},            Fig9Reference{F::ekf_e1, 0.1, 0.0523, 0, 2.88},
    Fig9Reference{F::ekf_e1, 0.5, 0.1030},             Fig9Reference{F::ekf_e1, 1, 0.1463, 0, 2.70},
    Fig9Reference{F::ekf_e1, 2, 0.2659, 0, 3.66},      Fig9Reference{F::ekf_e1, 5, 0.5296, 0, 7.62},
    Fig9Reference{F::ekf_e1, 10, 1.1306, 0, 467},      Fig9Reference{F::ekf_e1, 20, -1, kAll},
    Fig9Reference{F::ekf_es, 0.1, 0.0523},             Fig9Reference{F::ekf_es, 0.5, 0.1030},
    Fig9Reference{F::ekf_es, 1, 0.1463},               Fig9Reference{F::ekf_es, 2, 0.2660},
    Fig9Reference{F::ekf_es, 5, 0.5266},               Fig9Reference{F::ekf_es, 10, 1.1055, 0, 0, true},
    Fig9Reference{F::ekf_es, 20, 1.6025, 6, 0, true},  Fig9Reference{F::ekf_d1, 0.1, 0.0518, 0, 2.91},
    Fig9Reference{F::ekf_d1, 0.5, 0.0952},             Fig9Reference{F::ekf_d1, 1, 0.1211, 0, 3.08},
    Fig9Reference{F::ekf_d1, 2, 0.1871, 0, 4.33},      Fig9Reference{F::ekf_d1, 5, 0.4046, 0, 23.6},
    Fig9Reference{F::ekf_d1, 10, 7.4616, 0, 1.04e4},   Fig9Reference{F::ekf_d1, 20, -1, kAll},
    Fig9Reference{F::ekf_ds, 0.1, 0.0518, 0, 2.91},
    Fig9Reference{F::ekf_ds, 0.5, 0.0952},             Fig9Reference{F::ekf_ds, 1, 0.1211, 0, 3.08},
    Fig9Reference{F::ekf_ds, 2, 0.1871, 0, 4.31},      Fig9Reference{F::ekf_ds, 5, 0.2306, 0, 3.64},
    Fig9Reference{F::ekf_ds, 10, 0.3357, 0, 4.36},     Fig9Reference{F::ekf_ds, 20, 0.4214, 0, 5.17},
    Fig9Reference{F::vi_1, 0.1, 0.0518, 0, 2.91},      Fig9Reference{F::vi_1, 0.5, 0.0977},
    Fig9Reference{F::vi_1, 1, 0.1699, 0, 135},         Fig9Reference{F::vi_1, 2, 0.5248, 0, 1.78e3},
    Fig9Reference{F::vi_1, 5, 3.4859, 0, 6.08e4},      Fig9Reference{F::vi_1, 10, 3.6731, 0, 5.07e4},
    Fig9Reference{F::vi_1, 20, 4.0646, 0, 4.3e4},      Fig9Reference{F::vi_s, 0.1, 0.0518, 0, 2.91},
    Fig9Reference{F::vi_s, 0.5, 0.0951},               Fig9Reference{F::vi_s, 1, 0.1211, 0, 3.08},
    Fig9Reference{F::vi_s, 2, 0.1871, 0, 4.29},        Fig9Reference{F::vi_s, 5, 0.2306, 0, 3.65},
    Fig9Reference{F::vi_s, 10, 0.3357, 0, 4.35},       Fig9Reference{F::vi_s, 20, 0.4214, 0, 5.20},
};

}  // namespace

std::span<const Fig9Reference> fig9_reference() { return kTable; }

const Fig9Reference* fig9_reference_cell(FilterId filter, double period_s) {
  for (const Fig9Reference& r : kTable) {
    if (r.filter == filter && std::abs(r.period_s - period_s) < 1e-9) {
      return &r;
    }
  }
  return nullptr;
}

}  // namespace qvsim::experiments
