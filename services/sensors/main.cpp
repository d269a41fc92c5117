// qvsim-sensors: the sensors service as a process (docs/services.md, "Command line").
#include "common/service_main.hpp"
#include "sensors/sensors_service.hpp"

int main(int argc, char** argv) {
  using namespace qvsim::services;
  return run_service_main(argc, argv, "sensors", [](const ServiceContext& ctx) {
    SensorsOptions options;
    options.rejoin_tick = ctx.options.rejoin_tick;
    SensorsService service(ctx.scenario, ctx.bus, ctx.log, options);
    const SensorsSummary summary = service.run(ctx.stop);
    return ServiceResult{summary.ok, to_json(summary)};
  });
}
