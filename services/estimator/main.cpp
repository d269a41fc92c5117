// qvsim-estimator: the estimator service as a process (docs/services.md, "Command line").
#include "common/service_main.hpp"
#include "estimator/estimator_service.hpp"

int main(int argc, char** argv) {
  using namespace qvsim::services;
  return run_service_main(argc, argv, "estimator", [](const ServiceContext& ctx) {
    EstimatorOptions options;
    options.rejoin_tick = ctx.options.rejoin_tick;
    EstimatorService service(ctx.scenario, ctx.bus, ctx.log, options);
    const EstimatorSummary summary = service.run(ctx.stop);
    return ServiceResult{summary.ok, to_json(summary)};
  });
}
