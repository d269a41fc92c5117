#pragma once
// Fault recovery measured from the recording alone (docs/recording.md "Fault recovery"): for every
// kill, pause, loss and partition the launcher injected, when the target's own streams fell
// silent and came back in run.mcap, and when the loop was flowing again by the run monitor's rule
// (launch/fault_metrics.hpp, `recovery_s`) applied to what the recorder received. The system
// tests compare these figures with summary.json's, which the launcher computed live from its own
// monitor: two receivers, two clocks, one run.
//
// The faults. The launcher announces each step on qvsim/event (header.source "launcher", codes of
// messages::EventCode; texts of launch/fault_injector.cpp and fault_supervisor.cpp):
//   injected (100)  "fault 'NAME': kill (SIGKILL) S ...", "fault 'NAME': pause (SIGSTOP) S ...",
//                   "fault 'NAME': P% packet loss between H (S) and H2 (S2) ...",
//                   "fault 'NAME': partition of host H (S) ...", "fault 'NAME': K on S TOPIC ..." (topic
//                   faults: listed, no figures: their samples are not interrupted), or
//                   "fault 'NAME': KIND S skipped: not running" (listed, no figures);
//   restarted (101) "S restarted ...", resumed (102) "S resumed (SIGCONT)": the first of them for S
//                   published after the injection is the fault's return (kill, pause);
//   healed (107)    "fault 'NAME': ... removed ...": a network fault's return;
//   recovered (104) "fault 'NAME': recovered ...": the launcher's verdict, kept for comparison.
// Times of the launcher's steps are its Events' stamps (header.wall_time_ns: the CLOCK_REALTIME of
// the very steady-clock reading summary.json's figures start from, however late the publish ran). Stream samples have their writer's publish time (header.wall_time_ns) and
// their receipt (MCAP log_time, the recorder's CLOCK_REALTIME). All processes of a run share one
// kernel clock (network namespaces do not have clocks of their own), so the times compare.
//
// Per stream of the target S (messages::published_topics(S) but qvsim/event, which is not
// periodic; only samples with header.source = S; only streams with a sample published before the
// injection), t_inj the injection's publish time:
//   last_before      the sample published last before t_inj (tick, sim time, receipt);
//   first_after      the first sample received that was published at or after t_inj: a killed
//                    process's samples still in flight are "before", a paused one's are held;
//   silent_s         first_after.receipt − last_before.receipt: how long the recorder heard
//                    nothing of the stream;
//   sim_gap_s        first_after.sim − last_before.sim. In lockstep the loop stands still while a
//                    service is down, so on the streams the barrier waits for (keep-all: all but
//                    qvsim/status, a keep-last-1 heartbeat a reader may see only the newest of) this
//                    is at most step_sim_s; < 0 when ticks are published
//                    again (a dynamics resumed from its checkpoint). In real time ≈ silent_s × the
//                    real-time factor;
//   resumed_after_s  first_after.receipt − t_inj;
//   step_sim_s       the largest sim-time step between consecutive samples (publish order) of the
//                    last kPeriodSamples before t_inj: the stream's period.
// Per fault:
//   back_after_s          t_back − t_inj, t_back the return's Event (restarted, resumed, healed).
//                         The launcher's own step, as recorded: it must equal summary.json
//                         back_after_s within kBackTolerance_s.
//   back_sim_s            that Event's header.sim_time_s (the monitor's sim time then).
//   streams_back_after_s  the largest resumed_after_s: every stream of S back (none if one never
//                         resumed). Independent of the launcher: S's own samples.
//   recovered_after_s     the monitor's rule on the recording: t − t_inj for the first receipt t
//                         by which a truth sample and an estimate were each received after t_back,
//                         and, for an estimator or sensors fault, an estimate within
//                         kConvergedDeg of the truth of its tick, that truth's sim time >
//                         back_sim_s (matched when the later of the two is received, as the monitor
//                         matches; the tick's time, not the estimate's stamp: between two
//                         measurements the estimator stamps its estimates with the earlier one's
//                         time, and the monitor takes the truth's time when the truth comes second); for a
//                         network fault also every stream of S received after t_back (the
//                         recording's view of the monitor's "status writers matched again").
//   launcher_recovered_after_s  the launcher's recovered Event, publish − t_inj (what it said live).
// Agreement with the monitor's `recovery_s` (summary.json): the monitor decides at its poll, every
// 100 ms of wall clock (launch/launcher.cpp), after the sample that completes the rule has reached
// it, so it is later than the recorded figure by up to one poll period plus the poll's lateness on
// a loaded machine; the recorder and the monitor are two readers of the same writers, and either
// may receive a sample first by a few ms. Hence
//   −kRecoveryEarlyTolerance_s ≤ recovery_s − recovered_after_s ≤ kRecoveryLateTolerance_s.
// A network fault's monitor rule ends with DDS matching (every status writer matched and alive
// again), which no recording shows; its recorded stand-in, the cut-off service's first samples
// after the heal, follows the rematch by up to a period of those streams and the inputs they wait
// for, so there the monitor may be earlier by up to kNetworkRecoveryEarlyTolerance_s; and its
// status readers may see the writers alive again only a liveliness period after the first samples
// flowed (a CI run: samples 0.02 s after the heal, the monitor's rematch 1.0 s after it), so there
// it may also be later, by up to its own reported rematch time (`rematched_after_heal_s`).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "report/data.hpp"

namespace qvsim::report {

/// Estimate error below which the estimate counts as good again (the monitor's, kFaultConvergedDeg).
inline constexpr double kConvergedDeg = 1.0;
/// How many samples before the injection give a stream's period.
inline constexpr std::size_t kPeriodSamples = 20;
/// |recorded back_after_s − summary back_after_s|: the launcher stamps its Events with the instants
/// its figures use (launch/fault_supervisor.cpp), so what is left is CLOCK_REALTIME against
/// CLOCK_MONOTONIC (NTP slews ≤ 500 ppm) and the two clock reads of each stamp. (Stamped at
/// publish, a loaded machine put 21–22 ms between the two, past this bound.)
inline constexpr double kBackTolerance_s = 0.02;
/// The monitor may receive the deciding sample before the recorder does ...
inline constexpr double kRecoveryEarlyTolerance_s = 0.05;
/// ... and decides at its next poll (100 ms), late by scheduling on a loaded 2-core machine.
inline constexpr double kRecoveryLateTolerance_s = 0.3;
/// Network faults: the rematch the monitor waits for precedes the first recorded samples (the
/// controller's status every 0.25 s of wall clock at 4× real time, its commands after its first
/// estimate).
inline constexpr double kNetworkRecoveryEarlyTolerance_s = 0.5;

/// One sample of a stream: where it stands in sim time and when the recorder received it.
struct StreamMark final {
  std::uint64_t tick = 0;
  double sim_time_s = 0.0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
};

/// One stream of a fault's target across the fault.
struct StreamOutage final {
  std::string topic;
  StreamMark last_before;
  std::optional<StreamMark> first_after;  ///< none: the stream never came back
  double step_sim_s = 0.0;
  std::optional<double> silent_s;
  std::optional<double> sim_gap_s;
  std::optional<double> resumed_after_s;
};

/// One fault of the run as the recording shows it.
struct FaultRecovery final {
  std::string name;
  std::string kind;    ///< "kill", "pause", "loss", "partition", or a topic fault's kind
  std::string target;  ///< the service (loss: the first of the pair)
  std::string skipped;  ///< why there are no figures ("not running", "topic fault"), "" if there are
  std::uint64_t injected_tick = 0;  ///< the injection Event's header: the monitor's newest tick
  double injected_sim_s = 0.0;
  std::uint64_t injected_ns = 0;    ///< t_inj, publish time
  std::optional<double> back_after_s;
  std::optional<double> back_sim_s;
  std::vector<StreamOutage> streams;  ///< in messages::published_topics order
  std::optional<double> streams_back_after_s;
  std::optional<double> recovered_after_s;
  std::optional<double> launcher_recovered_after_s;
};

/// Every fault injection of the recording, in the order of its injection Events (receipt order).
std::vector<FaultRecovery> fault_recoveries(const Recording& recording);

/// The fault name of a launcher Event text "fault 'NAME'...", if it starts so.
std::optional<std::string> fault_name_of(const std::string& text);

}  // namespace qvsim::report
