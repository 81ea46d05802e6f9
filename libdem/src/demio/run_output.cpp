#include "grains/demio/run_output.h"

#include <cstring>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <vector>

#include "dem/csv_resume.h"
#include "grains/dem/bed.h"
#include "grains/shape/output_file.h"
#include "grains/checkpoint/checkpoint.h"
#include "grains/dem/effects.h"
#include "grains/dem/mesh_wall.h"
#include "grains/demio/progress.h"
#include "grains/demio/vtk_output.h"

namespace grains::dem {

namespace fs = std::filesystem;

namespace {

// What RunOutput stores in a checkpoint: "key=value" words.
struct OutputsRecord {
  std::int64_t series_rows = -1, coordination_rows = -1, vtk_frames = -1;
  int stage = -1, stage_end = 0;
};

OutputsRecord parse_record(const std::string& text) {
  OutputsRecord r;
  std::istringstream is(text);
  std::string word;
  while (is >> word) {
    const auto eq = word.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = word.substr(0, eq);
    const long long v = std::strtoll(word.c_str() + eq + 1, nullptr, 10);
    if (key == "series_rows") r.series_rows = v;
    else if (key == "coordination_rows") r.coordination_rows = v;
    else if (key == "vtk_frames") r.vtk_frames = v;
    else if (key == "stage") r.stage = static_cast<int>(v);
    else if (key == "stage_end") r.stage_end = static_cast<int>(v);
  }
  return r;
}


}  // namespace

RunOutput::RunOutput(const Scene& scene, std::string dir, bool resumed, bool progress,
                     const std::string& resume_record)
    : scene_(scene), dir_(std::move(dir)), progress_(progress) {
  Comm* comm = scene.sim.world.comm();
  writer_ = !comm || comm->rank() == 0;
  if (!writer_) {
    progress_ = false;
    const OutputsRecord rec = parse_record(resume_record);
    if (resumed && rec.stage_end && rec.stage == scene.sim.stage_index) ended_stage_ = rec.stage;
  }
  if (writer_) open_files(scene, resumed, resume_record);
  if (comm && comm->size() > 1) {
    // What decides whether a row is written (and so measured) again: rank 0's, from its files.
    std::vector<char> b(sizeof(std::int64_t) + 2 * sizeof(int));
    std::memcpy(b.data(), &last_row_step_, 8);
    std::memcpy(b.data() + 8, &last_row_stage_, 4);
    std::memcpy(b.data() + 12, &ended_stage_, 4);
    comm->broadcast(b, 0);
    std::memcpy(&last_row_step_, b.data(), 8);
    std::memcpy(&last_row_stage_, b.data() + 8, 4);
    std::memcpy(&ended_stage_, b.data() + 12, 4);
  }
  if (!writer_ && scene.output.vtk_every > 0) vtk_on_ = true;
}

void RunOutput::open_files(const Scene& scene, bool resumed, const std::string& resume_record) {
  fs::create_directories(dir_);
  const std::string csv = dir_ + "/series.csv", coord = dir_ + "/coordination.csv";
  const bool append = resumed && fs::exists(csv);
  const OutputsRecord rec = parse_record(resume_record);
  if (resumed) {
    // A run killed while writing left the temporaries of its atomic writes
    // (grains/shape/output_file.h) and a walls frame's ".probe": never listed, never complete.
    for (const fs::path& folder : {fs::path(dir_), fs::path(dir_) / "vtk"}) {
      std::error_code ec;
      std::vector<fs::path> stale;
      for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        const bool tmp = is_temporary_name(name);
        const bool probe = name.size() > 6 && name.compare(name.size() - 6, 6, ".probe") == 0;
        if ((tmp || probe) && it->is_regular_file()) stale.push_back(it->path());
      }
      for (const fs::path& f : stale) fs::remove(f, ec);
    }
  }
  if (append) {
    std::string last_row;
    // Cut the outputs back to the checkpoint: an interrupted run wrote rows after it that the
    // resumed run writes again.
    if (rec.series_rows >= 0) {
      csv_rows_ = output::cut_csv(csv, [&](std::int64_t k, const std::string&) { return k < rec.series_rows; }, &last_row);
    } else {
      const std::int64_t step = scene.sim.world.step_count;
      csv_rows_ = output::cut_csv(csv, [&](std::int64_t, const std::string& l) {
        const auto a = l.find(',');  // the second column is the step
        return a != std::string::npos && std::strtoll(l.c_str() + a + 1, nullptr, 10) <= step;
      }, &last_row);
    }
    // The last kept row's step and stage (columns 2 and 3), so a stage end is not repeated.
    {
      std::istringstream is(last_row);
      std::string t, st, sg;
      if (std::getline(is, t, ',') && std::getline(is, st, ',') && std::getline(is, sg, ',')) {
        last_row_step_ = std::strtoll(st.c_str(), nullptr, 10);
        last_row_stage_ = static_cast<int>(std::strtol(sg.c_str(), nullptr, 10));
      }
    }
    const std::int64_t keep_coord = rec.coordination_rows;
    coordination_rows_ = output::cut_csv(coord, [&](std::int64_t k, const std::string&) { return keep_coord < 0 || k < keep_coord; });
    if (rec.stage_end && rec.stage == scene.sim.stage_index) ended_stage_ = rec.stage;
  } else {
    std::error_code ec;
    fs::remove(coord, ec);  // appended per stage: a fresh run starts it afresh
  }
  csv_.open(csv, append ? std::ios::app : std::ios::trunc);
  if (!csv_) throw std::runtime_error(csv + ": cannot write");
  csv_ << std::setprecision(10);
  if (!append) csv_ << csv_header(scene.sim.world) << "\n";
  log_.open(dir_ + "/log.txt", resumed ? std::ios::app : std::ios::trunc);
  if (resumed)
    log_ << "resumed at step " << scene.sim.world.step_count << ", t = " << scene.sim.world.time << " (series cut back to "
         << csv_rows_ << " rows)\n";
  for (int k = 0; k < static_cast<int>(scene.sim.stages.size()); ++k)
    for (Effect* e : scene.sim.effects_of(k)) e->set_output_dir(dir_);
  for (const auto& w : scene.warnings) log_ << w << "\n";
  if (scene.output.vtk_every > 0) {
    VtkSeriesOptions o;
    o.surface_resolution = scene.output.surface_resolution;
    o.append = resumed;
    vtk_ = std::make_unique<VtkSeries>(dir_ + "/vtk", "", o);
    if (resumed && rec.vtk_frames >= 0) vtk_->truncate(static_cast<std::size_t>(rec.vtk_frames));
    vtk_on_ = true;
  }
}

RunOutput::~RunOutput() = default;

std::string RunOutput::csv_header(const World& w) {
  std::ostringstream o;
  o << "time,step,stage,kinetic_translational,kinetic_rotational,kinetic_total,potential,elastic_energy,total_energy,"
       "coordination,void_ratio,bed_void_ratio,contacts,wall_contacts,contact_pressure,contact_deviatoric";
  // A facet wall has no area or normal of its own: its translation along z and the force
  // the grains put on it (along z: a silo's load on its walls, cf. Janssen).
  for (const Wall& W : w.walls())
    if (W.kind == Wall::Kind::Mesh) {
      o << ",wall_" << W.name << "_position,wall_" << W.name << "_force_z";
      // A turning mesh (a drum): also the grains' torque on it about its axis (pivot, along
      // angular_velocity), N m; negative when the load resists the rotation.
      if (W.angular_velocity != Vec3::Zero()) o << ",wall_" << W.name << "_torque";
    } else {
      o << ",wall_" << W.name << "_position,wall_" << W.name << "_stress";
    }
  return o.str();
}

std::string RunOutput::csv_row(const World& w, int stage, const std::vector<Effect*>& fx) {
  const double kt = w.kinetic_translational(), kr = w.kinetic_rotational();
  double pot = 0;
  for (const Effect* e : fx) pot += e->potential_energy(w);
  const double el = w.elastic_energy();
  double vol;
  if (w.box) vol = w.box->volume(w.walls());
  else {
    const Vec3 d = w.domain_hi - w.domain_lo;
    vol = d.x() * d.y() * d.z();
  }
  const Mat3 s = w.contact_stress(vol);
  const Mat3 sym = 0.5 * (s + s.transpose());
  const double pr = sym.trace() / 3;
  const Mat3 dev = sym - pr * Mat3::Identity();
  const double q = std::sqrt(1.5 * dev.cwiseProduct(dev).sum());
  std::ostringstream o;
  o << std::setprecision(10) << w.time << "," << w.step_count << "," << stage << "," << kt << "," << kr << "," << kt + kr
    << "," << pot << "," << el << "," << kt + kr + pot << "," << w.mean_coordination() << "," << w.void_ratio() << ","
    << bed_measure(w).void_ratio << "," << w.total(w.stats.touching_pairs) << "," << w.total(w.stats.wall_contacts) << "," << pr << "," << q;
  for (std::size_t k = 0; k < w.walls().size(); ++k) {
    const Wall& W = w.wall(k);
    if (W.kind == Wall::Kind::Mesh) {
      o << "," << W.point.z() << "," << W.force.z();
      if (W.angular_velocity != Vec3::Zero()) o << "," << w.mesh_torque(k).dot(W.angular_velocity.normalized());
    }
    else o << "," << W.point.dot(W.normal.cwiseAbs()) << "," << ServoWalls::wall_stress(w, static_cast<int>(k));
  }
  return o.str();
}

void RunOutput::stage_started(const World& w, const Stage& s, int index) {
  fx_ = scene_.sim.effects_of(index);
  log_ << "stage " << index << " '" << s.name << "' starts at step " << w.step_count << ", t = " << w.time << "\n";
  log_.flush();
  if (progress_) {
    ProgressBar::Options o;
    o.label = s.name;
    const std::int64_t total = s.stop.steps > 0 ? s.stop.steps
                               : s.stop.time > 0 ? static_cast<std::int64_t>(std::ceil(s.stop.time / w.opt.dt)) : 0;
    bar_ = std::make_unique<ProgressBar>(static_cast<std::uint64_t>(total), o);
  }
  // A stage's first row; not when resuming from the checkpoint of this stage's end (the
  // interrupted run wrote it already).
  if (scene_.sim.stage_step == 0 && index != ended_stage_) {
    write_row(w, index);
    if (vtk_on_) write_vtk(w);
  }
}

void RunOutput::stepped(const World& w, const Stage&, int index, std::int64_t stage_step) {
  const OutputOptions& o = scene_.output;
  if (o.csv_every > 0 && w.step_count % o.csv_every == 0) write_row(w, index);
  if (vtk_on_ && w.step_count % o.vtk_every == 0) write_vtk(w);
  if (o.checkpoint_every > 0 && w.step_count % o.checkpoint_every == 0) checkpoint(scene_.sim, false);
  if (bar_) bar_->update(static_cast<std::uint64_t>(stage_step));
}

void RunOutput::stage_ended(const World& w, const Stage& s, int index, const std::string& why) {
  if (bar_) {
    bar_->finish();
    bar_.reset();
  }
  if (index == ended_stage_) {
    // Resumed from the checkpoint taken at this very stage end: its row, frame and histogram
    // are in the files already.
    ended_stage_ = -1;
    return;
  }
  const bool interrupted = why == "interrupted";
  // Interrupted: the checkpoint comes first, so the final row below (the state where the run
  // stopped, for the reader) is cut again on resume: the resumed run continues this stage
  // and an uninterrupted run has no row here.
  if (interrupted) checkpoint(scene_.sim, false);
  write_row(w, index);  // flushed there
  if (vtk_on_) write_vtk(w);
  {
    // Measured by every rank (collectives), written by rank 0.
    std::ostringstream line;
    line << "stage " << index << " '" << s.name << "' ends at step " << w.step_count << ", t = " << w.time
         << " (stop: " << why << "), coordination " << w.mean_coordination() << ", void ratio " << w.void_ratio()
         << ", bed void ratio " << bed_measure(w).void_ratio;
    for (const Effect* e : fx_)
      if (auto st = e->status(w); !st.empty()) line << ", " << st;
    log_ << line.str() << "\n";
    log_.flush();
  }
  if (interrupted) return;
  // Coordination histogram (paper Fig. 21D), appended per stage: of the whole world.
  const World whole = w.gathered();
  if (!writer_) {
    checkpoint(scene_.sim, true);
    return;
  }
  const auto z = whole.coordination();
  std::map<int, int> hist;
  for (int c : z) ++hist[c];
  const std::string path = dir_ + "/coordination.csv";
  const bool fresh = !fs::exists(path);
  {
    std::ofstream h(path, std::ios::app);
    if (fresh) h << "coordination,stage,count,fraction\n";
    for (const auto& [c, n] : hist) {
      h << c << "," << index << "," << n << "," << double(n) / double(z.size()) << "\n";
      ++coordination_rows_;
    }
    h.flush();
    if (!h) throw std::runtime_error(path + ": cannot write");
  }
  checkpoint(scene_.sim, true);
}

void RunOutput::note(const std::string& line) {
  log_ << line << "\n";
  log_.flush();
}

void RunOutput::write_row(const World& w, int index) {
  if (w.step_count == last_row_step_ && index == last_row_stage_) return;
  // Flushed per row (one write per csv_every steps), as triaxial.csv is: a long run's
  // progress shows in the file, not only at the next checkpoint. Every rank measures.
  const std::string row = csv_row(w, index, fx_);
  if (writer_) csv_ << row << "\n" << std::flush;
  ++csv_rows_;
  last_row_step_ = w.step_count;
  last_row_stage_ = index;
}

void RunOutput::checkpoint(const Simulation& sim, bool stage_end) {
  // Everything the record counts must be on disk before the checkpoint that names it.
  csv_.flush();
  std::ostringstream rec;
  rec << "series_rows=" << csv_rows_ << " coordination_rows=" << coordination_rows_
      << " vtk_frames=" << (vtk_ ? static_cast<long long>(vtk_->frames()) : -1LL) << " stage=" << sim.stage_index
      << " stage_end=" << (stage_end ? 1 : 0);
  save_checkpoint(checkpoint_path(), sim, scene_.hash, rec.str());
  ++checkpoints_;
}

void RunOutput::write_vtk(const World& wr) {
  // The whole world in id order (World::gathered): the same frames from any number of ranks
  // and from a resumed run; every rank gathers, rank 0 writes.
  const World whole = wr.gathered();
  if (!writer_) return;
  const World& w = whole;
  // One frame per time: a stage end on a vtk_every step, and the next stage's start, show
  // the same state.
  if (vtk_->frames() > 0 && vtk_->last_time() == w.time) return;
  ParticleFrame pf;
  const std::size_t n = w.particles().size();
  const auto z = w.coordination();
  for (std::size_t k = 0; k < n; ++k) {
    const ShapeEntry& e = w.shape_of(k);
    // The frame wants the shape-frame origin and world <- shape orientation.
    const Mat3 R = w.particles().rot[k];
    const Vec3 origin = w.particles().x[k] - R * e.mass_centre();
    const Quat q(R);
    pf.id.push_back(w.particles().id[k]);
    pf.position.push_back({origin.x(), origin.y(), origin.z()});
    pf.quaternion.push_back({q.w(), q.x(), q.y(), q.z()});
    pf.shape.push_back(e.shape.params());
    pf.velocity.push_back({w.particles().v[k].x(), w.particles().v[k].y(), w.particles().v[k].z()});
    pf.angular_velocity.push_back({w.particles().omega[k].x(), w.particles().omega[k].y(), w.particles().omega[k].z()});
    pf.force.push_back({w.particles().f[k].x(), w.particles().f[k].y(), w.particles().f[k].z()});
    pf.coordination.push_back(z[k]);
  }
  ContactFrame cf;
  if (scene_.output.vtk_contacts)
    for (std::size_t k = 0; k < w.pairs().size(); ++k) {
      if (!w.pairs().touching[k]) continue;
      const std::uint32_t i = w.pairs().i[k], j = w.pairs().j[k];
      const Vec3 a = w.particles().x[i], b = w.particles().x[j], c = w.pairs().point[k], f = -w.pairs().force[k];
      const Vec3 nrm = (b - a).normalized();
      cf.ids.push_back({w.particles().id[i], w.particles().id[j]});
      cf.end_a.push_back({a.x(), a.y(), a.z()});
      cf.end_b.push_back({b.x(), b.y(), b.z()});
      cf.contact_point.push_back({c.x(), c.y(), c.z()});
      cf.normal.push_back({nrm.x(), nrm.y(), nrm.z()});
      cf.force.push_back({f.x(), f.y(), f.z()});
      cf.normal_force.push_back(w.pairs().fn[k]);
      cf.overlap.push_back(w.pairs().depth[k]);
    }
  WallFrame wf;
  const Vec3 lo = w.box ? w.box->lo(w.walls()) : w.domain_lo, hi = w.box ? w.box->hi(w.walls()) : w.domain_hi;
  for (std::size_t k = 0; k < w.walls().size(); ++k) {
    const Wall& W = w.wall(k);
    if (W.kind != Wall::Kind::Plane) continue;
    PlaneWall pw;
    pw.id = static_cast<std::int64_t>(k);
    // Draw the plane over the box (or domain) extents in its own two in-plane axes.
    const Vec3 mid = 0.5 * (lo + hi);
    const Vec3 centre = mid - (mid - W.point).dot(W.normal) * W.normal;
    Vec3 u = W.normal.unitOrthogonal(), v = W.normal.cross(u);
    const Vec3 half = 0.5 * (hi - lo);
    const double su = half.cwiseProduct(u.cwiseAbs()).norm(), sv = half.cwiseProduct(v.cwiseAbs()).norm();
    u *= su > 0 ? su : 1;
    v *= sv > 0 ? sv : 1;
    pw.centre = {centre.x(), centre.y(), centre.z()};
    pw.normal = {W.normal.x(), W.normal.y(), W.normal.z()};
    pw.half_u = {u.x(), u.y(), u.z()};
    pw.half_v = {v.x(), v.y(), v.z()};
    pw.force = {W.force.x(), W.force.y(), W.force.z()};
    wf.planes.push_back(pw);
  }
  for (std::size_t k = 0; k < w.walls().size(); ++k) {
    const Wall& W = w.wall(k);
    if (W.kind != Wall::Kind::Mesh || !W.mesh) continue;
    MeshWall mw;
    mw.id = static_cast<std::int64_t>(k);
    for (const Vec3& v : W.mesh->v) {
      const Vec3 x = W.to_world(v);
      mw.vertices.push_back({x.x(), x.y(), x.z()});
    }
    for (const auto& t : W.mesh->tri)
      mw.triangles.push_back({static_cast<std::int32_t>(t[0]), static_cast<std::int32_t>(t[1]), static_cast<std::int32_t>(t[2])});
    mw.force = {W.force.x(), W.force.y(), W.force.z()};
    wf.meshes.push_back(std::move(mw));
  }
  vtk_->write(w.time, pf, cf, wf);
}

}  // namespace grains::dem
