#pragma once
// The runs behind `qvsim paper` (see paper_command.hpp for what they reproduce): each run writes
// its decimated CSV(s), adds itself to the manifest, and returns the statistics summary.md
// reports, taken over every step.
#include <array>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/physics_scenario.hpp"
#include "physics/spacecraft_model.hpp"
#include "experiments/trajectory_run.hpp"

namespace qvsim::experiments::paper {

inline constexpr double kFreeBodyStep_s = 0.2;
inline constexpr long kCheckpointSteps = 100'000;  // vi_spec §10.3 reports 1e5 and 1e6 steps
inline constexpr long kDetailSteps = 500;          // the first 100 s at every step, for the ω plot
inline constexpr double kDamperStep_s = 0.3;
inline constexpr long kDamperSteps = 1000;
inline constexpr double kDamperInertia = 0.2;
inline constexpr std::array<double, 4> kDampings = {0.1, 1.0, 10.0, 100.0};
// With a damper and no inputs E can only decay, so E > 10 E0 means the method has gone unstable.
inline constexpr double kBlowUpFactor = 10.0;

struct Settings final {
  std::filesystem::path out_dir;
  bool quick = false;
  bool plots = true;
  std::string python = "/usr/bin/python3";
  std::string plot_script;  // tools/plots/paper_plots.py unless --plot-script
  long free_body_steps = 1'000'000;
  long free_body_every = 100;  // ≤ ~10k rows per CSV
  // Bounds of the diverging RK45 free-body run (see paper_command.hpp).
  double rk45_energy_limit = 100.0;
  long rk45_internal_step_budget = 20'000'000;
  double rk45_wall_budget_s = 60.0;
};

struct ManifestRow final {
  std::string section;  // A or B
  std::string damping;  // "" in A
  std::string method;
  std::string file;
  std::string detail_file;  // "" if none
  std::string status;       // completed | stopped | failed
};

struct Maxima final {
  double energy = 0.0;         // max |E − E0| / E0
  double momentum = 0.0;       // max ‖H − H0‖ / ‖H0‖
  double momentum_norm = 0.0;  // max |‖H‖ − ‖H0‖| / ‖H0‖
  double q_norm = 0.0;         // max |‖q‖ − 1|
};

struct FreeBodyRun final {
  std::string method;
  long steps_planned = 0;
  RunOutcome outcome;
  Maxima full;
  Maxima checkpoint;  // over the first kCheckpointSteps steps
  bool reached_checkpoint = false;
  long checkpoint_internal_steps = 0;
  long checkpoint_rhs_evaluations = 0;
  double energy_end_rel = 0.0;  // E_end / E0 − 1
  long internal_steps = 0;
  long rhs_evaluations = 0;
  std::string stop_reason;  // empty when the run completed
  bool diverged = false;    // stopped by the energy bound (rather than a budget or a failure)
  double t_end_s = 0.0;
  double energy0 = 0.0;
  double momentum0 = 0.0;
};

struct DamperRun final {
  std::string method;
  double damping = 0.0;
  RunOutcome outcome;
  double energy_end = 0.0;
  double max_abs_energy_error = 0.0;  // max |E − E_ref| over the output times
  double max_momentum_drift = 0.0;    // max ‖H − H0‖ / ‖H0‖
  long node_energy_rises = 0;         // steps with E_k > E_{k−1}
  std::optional<long> increment_energy_rises;  // VI only: steps with E_d,k > E_d,k−1
  long internal_steps = 0;
  long rhs_evaluations = 0;
  std::string stop_reason;
  bool unstable = false;  // stopped by the blow-up test (rather than by an IntegrationError)
  double t_end_s = 0.0;
};

struct DamperCase final {
  double damping = 0.0;
  double energy0 = 0.0;
  double momentum0 = 0.0;
  double energy_limit = 0.0;  // E_∞ = ‖H‖² / (2 λ_max(I_G + I_D 1))
  std::vector<double> reference_energy;
  DamperRun reference;
  std::vector<DamperRun> runs;
};

/// (A): one method on the free body for s.free_body_steps steps of kFreeBodyStep_s; rk45 bounded.
FreeBodyRun run_free_body(const Settings& s, core::IntegratorKind kind, const physics::SpacecraftModel& model,
                          const physics::AttitudeState& x0, std::vector<ManifestRow>& manifest);
/// (B): the reference and every method for one damping value.
DamperCase run_damper_case(const Settings& s, double damping, std::vector<ManifestRow>& manifest);
/// DIR/manifest.csv, read by tools/plots/paper_plots.py.
void write_manifest(const Settings& s, const std::vector<ManifestRow>& manifest);

/// printf into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
/// "0.1", "1", "10", "100": the damping as it appears in file names and tables.
std::string damping_label(double damping);

/// A file written in full or reported: close() throws std::runtime_error if any write failed.
class OutputFile final {
 public:
  explicit OutputFile(const std::filesystem::path& path);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();
  std::FILE* get() const { return file_; }
  void close();

 private:
  std::filesystem::path path_;
  std::FILE* file_;
};

}  // namespace qvsim::experiments::paper
