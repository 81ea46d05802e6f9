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
#include <cstdint>
#include <string>

#include "grains/scene/scene.h"

namespace grains::dem {

class ProgressBar;
class VtkSeries;

class RunOutput : public Observer {
 public:
  // `resumed`: continue the existing series instead of starting it afresh. `resume_record`:
  // the outputs record load_checkpoint returned; the series, the coordination histogram and
  // the VTK collections are cut back (atomically) to what they held when that checkpoint
  // was taken, so the rows an interrupted run wrote after it are not repeated. An empty
  // record (version-1 checkpoint) cuts series.csv after the checkpoint's step instead.
  RunOutput(const Scene& scene, std::string dir, bool resumed, bool progress,
            const std::string& resume_record = {});
  ~RunOutput() override;
  void stage_started(const World& w, const Stage& s, int index) override;
  void stepped(const World& w, const Stage& s, int index, std::int64_t stage_step) override;
  void stage_ended(const World& w, const Stage& s, int index, const std::string& why) override;
  // Write a checkpoint now (e.g. on SIGINT), with the outputs record of this moment.
  void checkpoint(const Simulation& sim) { checkpoint(sim, false); }
  // One line into log.txt (e.g. why the run stopped).
  void note(const std::string& line);
  const std::string& dir() const { return dir_; }
  std::string checkpoint_path() const { return dir_ + "/checkpoint.bin"; }
  // Checkpoints this object wrote.
  std::int64_t checkpoints_written() const { return checkpoints_; }

  // One row of series.csv for the current state, and its header (for tests and benches).
  static std::string csv_header(const World& w);
  static std::string csv_row(const World& w, int stage, const std::vector<Effect*>& fx);

 private:
  void write_vtk(const World& w);
  void checkpoint(const Simulation& sim, bool stage_end);
  void write_row(const World& w, int index);
  const Scene& scene_;
  std::string dir_;
  bool progress_;
  // Rank 0 of a decomposed run, or the only process, writes the files; the other ranks take
  // part in the same measurements and gatherings (collectives) and write nothing.
  bool writer_ = true;
  bool vtk_on_ = false;  // frames are written (vtk_: rank 0's writer)
  void open_files(const Scene& scene, bool resumed, const std::string& resume_record);
  std::ofstream csv_, log_;
  std::unique_ptr<ProgressBar> bar_;
  std::unique_ptr<VtkSeries> vtk_;
  std::vector<Effect*> fx_;
  // Rows written so far (including those of the run this one resumes).
  std::int64_t csv_rows_ = 0, coordination_rows_ = 0;
  // Step and stage of the last row: a stage end on a csv_every step is not written twice.
  std::int64_t last_row_step_ = -1;
  int last_row_stage_ = -1;
  // Resumed from a checkpoint taken at the end of this stage: its end was already written.
  int ended_stage_ = -1;
  std::int64_t checkpoints_ = 0;
};

}  // namespace grains::dem
