# qvsim per-topic QoS (docs/dds.md). Read by libs/bus (a copy is compiled in; BusConfig.qos_file
# overrides it) and applied IN CODE by the Fast DDS, Cyclone DDS and in-process backends alike, so
# the two vendors always run the same table. Writers and readers of a topic use the same entry.
# Change `version` when the format changes; libs/bus/qos_profile.hpp documents the keys.
#
# Vendor defaults differ (Fast DDS writers: reliable + transient_local; both readers best effort),
# so every key is given explicitly. Deadlines and leases are wall-clock milliseconds.
version: 1
sets:
  # Real-time pacing: nothing waits; late or lost state/measurements are handled by staleness
  # rules (zero-order hold, deadlines, safe mode).
  realtime:
    qvsim/state:
      {reliability: best_effort, history: keep_last, depth: 1, durability: volatile}
    qvsim/measurement/vector:
      {reliability: best_effort, history: keep_last, depth: 16, durability: volatile}
    qvsim/measurement/gyro:
      {reliability: best_effort, history: keep_last, depth: 16, durability: volatile}
    qvsim/command:
      {reliability: reliable, history: keep_all, max_samples: 1000, durability: volatile, deadline_ms: 1000}
    qvsim/estimate:
      {reliability: reliable, history: keep_last, depth: 1, durability: volatile, deadline_ms: 1000}
    qvsim/status:
      {reliability: reliable, history: keep_last, depth: 1, durability: transient_local, liveliness_lease_ms: 3000}
    qvsim/event:
      {reliability: reliable, history: keep_all, max_samples: 1000, durability: volatile}
    qvsim/fault:
      {reliability: reliable, history: keep_all, max_samples: 100, durability: volatile}
  # Lockstep: every consumer waits at the tick barrier for the samples scheduled up to tick k, so
  # each of those must arrive: reliable and keep_all (dds_notes.md pitfall 10: a small keep_last
  # loses samples under packet loss even when reliable). Transient-local: "matched" is one-sided
  # (a writer counts a reader it has discovered before the reader has discovered it), and a
  # volatile reader would then drop tick 0 as history; with transient_local it is delivered late.
  # A late joiner gets the newest max_samples of a topic: Fast DDS from its writer history,
  # Cyclone from a keep-last durability service of that depth (libs/bus/cyclone). Cyclone's
  # keep-all durability service, used before, kept every sample of a run and made its 3-hop
  # lockstep chain 2.5x slower (p50 213-255 -> 71-97 us) and the Cyclone demo's steady speed
  # 1.5-2.2x slower relative to Fast DDS (docs/performance.md, "The vendors' own chain").
  lockstep:
    # max_blocking_ms 5000: a reader that acknowledges slowly (a recorder across hosts, a loaded
    # machine) holds the writer back — lockstep runs at the pace of its slowest reader — instead
    # of failing the write after the default 100 ms; a reader that is gone is unmatched when its
    # participant's lease ends.
    qvsim/state:
      {reliability: reliable, history: keep_all, max_samples: 1000, max_blocking_ms: 5000, durability: transient_local}
    qvsim/measurement/vector:
      {reliability: reliable, history: keep_all, max_samples: 1000, max_blocking_ms: 5000, durability: transient_local}
    qvsim/measurement/gyro:
      {reliability: reliable, history: keep_all, max_samples: 1000, max_blocking_ms: 5000, durability: transient_local}
    qvsim/command:
      {reliability: reliable, history: keep_all, max_samples: 1000, max_blocking_ms: 5000, durability: transient_local, deadline_ms: 1000}
    qvsim/estimate:
      {reliability: reliable, history: keep_all, max_samples: 1000, max_blocking_ms: 5000, durability: transient_local, deadline_ms: 1000}
    qvsim/status:
      {reliability: reliable, history: keep_last, depth: 1, durability: transient_local, liveliness_lease_ms: 3000}
    qvsim/event:
      {reliability: reliable, history: keep_all, max_samples: 1000, durability: volatile}
    qvsim/fault:
      {reliability: reliable, history: keep_all, max_samples: 100, durability: volatile}
