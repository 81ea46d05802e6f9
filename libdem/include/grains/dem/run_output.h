// What a run writes into its folder, as a stage Observer:
//   series.csv         time series every csv_every steps: energies, coordination, void
//                      ratio, contact pressure, wall positions and stresses
//   coordination.csv   per stage end: histogram of per-particle coordination numbers
//   vtk/               demio's VTK series (particles, contacts, walls) every vtk_every steps
//   checkpoint.bin     every checkpoint_every steps and at every stage end (atomic)
//   log.txt            stage starts/ends with the reason they stopped
// and draws a progress bar per stage.
#pragma once

#include <fstream>
#include <memory>
#include <string>

#include "grains/dem/scene.h"

namespace grains::dem {

class ProgressBar;
class VtkSeries;

class RunOutput : public Observer {
 public:
  // `resumed`: append to the existing series instead of starting it afresh.
  RunOutput(const Scene& scene, std::string dir, bool resumed, bool progress);
  ~RunOutput() override;
  void stage_started(const World& w, const Stage& s, int index) override;
  void stepped(const World& w, const Stage& s, int index, std::int64_t stage_step) override;
  void stage_ended(const World& w, const Stage& s, int index, const std::string& why) override;
  // Write a checkpoint now (e.g. on SIGINT).
  void checkpoint(const Simulation& sim) const;
  const std::string& dir() const { return dir_; }
  std::string checkpoint_path() const { return dir_ + "/checkpoint.bin"; }

  // One row of series.csv for the current state, and its header (for tests and benches).
  static std::string csv_header(const World& w);
  static std::string csv_row(const World& w, int stage, const std::vector<Effect*>& fx);

 private:
  void write_vtk(const World& w);
  const Scene& scene_;
  std::string dir_;
  bool progress_;
  std::ofstream csv_, log_;
  std::unique_ptr<ProgressBar> bar_;
  std::unique_ptr<VtkSeries> vtk_;
  std::vector<Effect*> fx_;
};

}  // namespace grains::dem
