// qvsim-controller: the controller service as a process (docs/services.md).
#include "common/service_main.hpp"
#include "controller/controller_service.hpp"

int main(int argc, char** argv) {
  using namespace qvsim::services;
  return run_service_main(argc, argv, "controller", [](const ServiceContext& ctx) {
    ControllerOptions options;
    options.rejoin_tick = ctx.options.rejoin_tick;
    ControllerService service(ctx.scenario, ctx.bus, ctx.log, options);
    const ControllerSummary summary = service.run(ctx.stop);
    return ServiceResult{summary.ok, to_json(summary)};
  });
}
