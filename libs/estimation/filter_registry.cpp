#include "estimation/filter_registry.hpp"

#include <limits>
#include <stdexcept>

#include "estimation/euler_propagator.hpp"
#include "estimation/rk4_propagator.hpp"
#include "estimation/vi_propagator.hpp"

namespace qvsim::estimation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// kFilterIds holds each enumerator once, in enum order: a new id that is not listed fails here.
static_assert([] {
  for (std::size_t i = 0; i < kFilterIds.size(); ++i) {
    if (static_cast<std::size_t>(kFilterIds[i]) != i) {
      return false;
    }
  }
  return kFilterIds.back() == FilterId::vi_s;
}());

}  // namespace

std::string_view filter_name(FilterId id) {
  switch (id) {  // no default: -Wswitch names a new id that has no name
    case FilterId::ekf_eu: return "ekf-eu";
    case FilterId::ekf_e1: return "ekf-e1";
    case FilterId::ekf_es: return "ekf-es";
    case FilterId::ekf_d1: return "ekf-d1";
    case FilterId::ekf_ds: return "ekf-ds";
    case FilterId::vi_1: return "vi-1";
    case FilterId::vi_s: return "vi-s";
  }
  throw std::invalid_argument("filter registry: not a filter id (" + std::to_string(static_cast<int>(id)) + ")");
}

FilterId parse_filter(std::string_view name) {
  for (const FilterId id : kFilterIds) {
    if (filter_name(id) == name) {
      return id;
    }
  }
  throw std::invalid_argument("unknown filter '" + std::string(name) + "' (known: " + filter_names() + ")");
}

std::string filter_names(std::string_view separator) {
  std::string out;
  for (const FilterId id : kFilterIds) {
    if (!out.empty()) {
      out += separator;
    }
    out += filter_name(id);
  }
  return out;
}

std::unique_ptr<ErrorStatePropagator> make_propagator(FilterId id, const TorqueFreeModel& model, double h_max_s) {
  switch (id) {
    case FilterId::ekf_eu:
      return std::make_unique<EulerPropagator>(model);
    case FilterId::ekf_e1:
      return std::make_unique<Rk4Propagator>(model, Rk4PropagatorOptions{kInf, Rk4Transition::first_order});
    case FilterId::ekf_es:
      return std::make_unique<Rk4Propagator>(model, Rk4PropagatorOptions{h_max_s, Rk4Transition::first_order});
    case FilterId::ekf_d1:
      return std::make_unique<Rk4Propagator>(model, Rk4PropagatorOptions{kInf, Rk4Transition::variational});
    case FilterId::ekf_ds:
      return std::make_unique<Rk4Propagator>(model, Rk4PropagatorOptions{h_max_s, Rk4Transition::variational});
    case FilterId::vi_1:
      return std::make_unique<ViPropagator>(model, ViPropagatorOptions{kInf, kInf});
    case FilterId::vi_s:
      return std::make_unique<ViPropagator>(model, ViPropagatorOptions{h_max_s, 0.5});
  }
  throw std::invalid_argument("filter registry: not a filter id (" + std::to_string(static_cast<int>(id)) + ")");
}

}  // namespace qvsim::estimation
