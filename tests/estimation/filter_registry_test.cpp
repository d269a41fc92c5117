// The filter ids (filter_registry.hpp): every id has one name that parses back to it, anything
// else is refused with a message naming the known ids, and every id makes its propagator.
#include "estimation/filter_registry.hpp"

#include <iterator>
#include <set>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>


namespace qvsim::estimation {
namespace {

const TorqueFreeModel kModel(Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal());

TEST(FilterRegistry, EveryIdRoundTripsThroughItsName) {
  std::set<std::string> names;
  for (const FilterId id : kFilterIds) {
    const std::string name(filter_name(id));
    EXPECT_TRUE(names.insert(name).second) << name << " twice";
    EXPECT_EQ(parse_filter(name), id) << name;
  }
  EXPECT_EQ(names.size(), kFilterIds.size());
  // The spec's ids (mekf_spec §6), in its order.
  EXPECT_EQ(filter_names(), "ekf-eu, ekf-e1, ekf-es, ekf-d1, ekf-ds, vi-1, vi-s");
  EXPECT_EQ(filter_names(","), "ekf-eu,ekf-e1,ekf-es,ekf-d1,ekf-ds,vi-1,vi-s");
}

TEST(FilterRegistry, UnknownNamesAreRefusedWithTheKnownOnes) {
  for (const char* bad : {"", "ekf-x1", "VI-S", "vi-s ", " vi-s", "vi_s", "vi"}) {
    try {
      parse_filter(bad);
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), std::string("unknown filter '") + bad + "' (known: " + filter_names() + ")");
    }
  }
}

TEST(FilterRegistry, EveryIdMakesItsPropagator) {
  // Integrator family and substeps over 1 s with h_max = 0.1 s: the -s and -ds variants substep,
  // the others take one step (|ω̂|Δt ≈ 1 rad is feasible for one VI step of this body).
  struct Expected {
    FilterId id;
    const char* family;
    bool substeps;
  };
  const Expected expected[] = {
      {FilterId::ekf_eu, "euler", false}, {FilterId::ekf_e1, "rk4", false}, {FilterId::ekf_es, "rk4", true},
      {FilterId::ekf_d1, "rk4", false},   {FilterId::ekf_ds, "rk4", true},  {FilterId::vi_1, "vi", false},
      {FilterId::vi_s, "vi", true},
  };
  ASSERT_EQ(std::size(expected), kFilterIds.size());
  for (const Expected& e : expected) {
    const auto p = make_propagator(e.id, kModel, 0.1);
    ASSERT_NE(p, nullptr) << filter_name(e.id);
    EXPECT_EQ(p->name(), e.family) << filter_name(e.id);
    const Prediction x = p->propagate(physics::Quat::Identity(), Eigen::Vector3d(0.5, -0.6, 0.4), 1.0);
    EXPECT_TRUE(x.q_BN.coeffs().allFinite() && x.omega_BN_B.allFinite() && x.Phi.allFinite()) << filter_name(e.id);
    EXPECT_NEAR(x.q_BN.norm(), 1.0, 1e-12) << filter_name(e.id);
    if (e.substeps) {
      EXPECT_GE(x.substeps, 10) << filter_name(e.id);
    } else {
      EXPECT_EQ(x.substeps, 1) << filter_name(e.id);
    }
  }
  for (const FilterId id : {FilterId::ekf_es, FilterId::ekf_ds, FilterId::vi_s}) {
    EXPECT_THROW(make_propagator(id, kModel, 0.0), std::invalid_argument) << filter_name(id);
  }
}

}  // namespace
}  // namespace qvsim::estimation
