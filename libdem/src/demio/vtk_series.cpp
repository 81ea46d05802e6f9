// .pvd collections and the VtkSeries time-series writer.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include "grains/shape/output_file.h"
#include "grains/demio/vtk_output.h"

namespace grains::dem {

namespace fs = std::filesystem;

namespace {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string numbered(const std::string& base, const char* kind, std::size_t i, const char* ext) {
  char num[32];
  std::snprintf(num, sizeof num, "_%06zu", i);
  return base + kind + num + ext;
}

}  // namespace

void write_pvd(const fs::path& path, const std::vector<PvdEntry>& entries) {
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
     << "  <Collection>\n";
  char t[40];
  for (const auto& e : entries) {
    // %.17g round-trips a double exactly, so a resumed series compares times bit for bit.
    std::snprintf(t, sizeof t, "%.17g", e.time);
    os << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\"" << xml_escape(e.file)
       << "\"/>\n";
  }
  os << "  </Collection>\n</VTKFile>\n";
  write_file_atomically(path.string(), os.str());
}

std::vector<PvdEntry> read_pvd(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw std::runtime_error(path.string() + ": no such .pvd file");
  // VTK's own XML parser: the one ParaView uses for collections.
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(path.string().c_str());
  if (parser->Parse() != 1 || !parser->GetRootElement())
    throw std::runtime_error(path.string() + ": not well-formed XML");
  vtkXMLDataElement* root = parser->GetRootElement();
  if (std::string(root->GetName()) != "VTKFile" || !root->GetAttribute("type") ||
      std::string(root->GetAttribute("type")) != "Collection")
    throw std::runtime_error(path.string() + ": not a VTKFile of type Collection");
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  if (!coll) throw std::runtime_error(path.string() + ": no <Collection> element");
  std::vector<PvdEntry> out;
  for (int i = 0; i < coll->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* e = coll->GetNestedElement(i);
    if (std::string(e->GetName()) != "DataSet") continue;
    const char* ts = e->GetAttribute("timestep");
    const char* file = e->GetAttribute("file");
    if (!file)
      throw std::runtime_error(path.string() + ": DataSet " + std::to_string(i) + " has no file attribute");
    PvdEntry entry;
    entry.file = file;
    if (ts) {
      char* end = nullptr;
      entry.time = std::strtod(ts, &end);
      if (end == ts || *end != '\0')
        throw std::runtime_error(path.string() + ": DataSet " + std::to_string(i) + " timestep '" + ts +
                                 "' is not a number");
    }
    out.push_back(std::move(entry));
  }
  return out;
}

VtkSeries::VtkSeries(fs::path dir, std::string basename, VtkSeriesOptions options)
    : dir_(std::move(dir)), base_(std::move(basename)), opt_(options) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw std::runtime_error("cannot create output folder " + dir_.string() + (ec ? ": " + ec.message() : ""));
  if (opt_.append) {
    auto load = [&](const char* kind, std::vector<PvdEntry>& into) {
      const fs::path p = pvd_path(kind);
      if (fs::exists(p)) into = read_pvd(p);
    };
    load("particles", particles_);
    load("contacts", contacts_);
    load("walls", walls_);
    load("surfaces", surfaces_);
    renumber();
  }
}

void VtkSeries::renumber() {
  // Frame k is numbered k, as an uninterrupted run numbers it: a frame an interrupted run
  // wrote after its last checkpoint is listed nowhere and is written again under its own
  // number. Only collections with gaps (from a build that numbered past such frames) go on
  // after their highest listed number, so no listed file is replaced.
  next_ = particles_.size();
  for (const auto* list : {&particles_, &contacts_, &walls_, &surfaces_})
    for (const PvdEntry& e : *list) {
      const std::size_t dot = e.file.rfind('.'), us = e.file.rfind('_', dot);
      if (dot == std::string::npos || us == std::string::npos || dot <= us + 1) continue;
      const std::string digits = e.file.substr(us + 1, dot - us - 1);
      if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
      next_ = std::max<std::size_t>(next_, std::stoull(digits) + 1);
    }
}

void VtkSeries::truncate(std::size_t n) {
  if (n >= particles_.size()) return;
  auto cut = [n](std::vector<PvdEntry>& v) {
    if (v.size() > n) v.resize(n);
  };
  cut(particles_);
  cut(contacts_);
  cut(walls_);
  cut(surfaces_);
  write_pvd(pvd_path("particles"), particles_);
  write_pvd(pvd_path("contacts"), contacts_);
  write_pvd(pvd_path("walls"), walls_);
  if (fs::exists(pvd_path("surfaces"))) write_pvd(pvd_path("surfaces"), surfaces_);
  // The wall file of the last kept frame may differ from the cached one (write() compares
  // the next frame's walls with that file's bytes).
  last_walls_.reset();
  renumber();
}

fs::path VtkSeries::pvd_path(const std::string& kind) const { return dir_ / (base_ + kind + ".pvd"); }

std::size_t VtkSeries::write(double time, const ParticleFrame& particles, const ContactFrame& contacts,
                             const WallFrame& walls) {
  if (opt_.append && next_ > 0 && !particles_.empty()) {
    // Resuming: drop the frames at or after the resumed time (written by the interrupted run
    // after its last checkpoint), once, so the collections stay monotonic.
    auto trim = [time](std::vector<PvdEntry>& v) {
      while (!v.empty() && v.back().time >= time) v.pop_back();
    };
    trim(particles_);
    trim(contacts_);
    trim(walls_);
    trim(surfaces_);
    opt_.append = false;
    renumber();
    last_walls_.reset();
  }
  const std::size_t i = next_;
  const std::string pf = numbered(base_, "particles", i, ".vtu");
  const std::string cf = numbered(base_, "contacts", i, ".vtp");
  write_particles_vtu(dir_ / pf, particles, opt_.write);
  write_contacts_vtp(dir_ / cf, contacts, opt_.write);
  std::string wf;
  if (last_walls_ && *last_walls_ == walls) {
    wf = last_walls_file_;
  } else if (!last_walls_ && !walls_.empty()) {
    // Resumed: the walls an uninterrupted run would have cached are those of the last kept
    // frame's file; the same walls give the same bytes (raw binary values), and then that
    // file is listed again, as the uninterrupted run lists it.
    const std::string fresh = numbered(base_, "walls", i, ".vtp");
    const fs::path probe = dir_ / (fresh + ".probe");
    write_walls_vtp(probe, walls, opt_.write);
    std::ifstream a(probe, std::ios::binary), b(dir_ / walls_.back().file, std::ios::binary);
    const std::string pa{std::istreambuf_iterator<char>(a), {}}, pb{std::istreambuf_iterator<char>(b), {}};
    std::error_code ec;
    if (b && pa == pb) {
      wf = walls_.back().file;
      fs::remove(probe, ec);
    } else {
      wf = fresh;
      fs::rename(probe, dir_ / wf, ec);
      if (ec) throw std::runtime_error((dir_ / wf).string() + ": cannot rename the walls frame into place: " + ec.message());
    }
    last_walls_ = walls;
    last_walls_file_ = wf;
  } else {
    wf = numbered(base_, "walls", i, ".vtp");
    write_walls_vtp(dir_ / wf, walls, opt_.write);
    last_walls_ = walls;
    last_walls_file_ = wf;
  }
  std::string sf;
  if (opt_.surface_resolution > 0) {
    sf = numbered(base_, "surfaces", i, ".vtp");
    write_surfaces_vtp(dir_ / sf, particles, opt_.surface_resolution, opt_.write);
  }
  // Data files first, collections last: an interruption between the two leaves collections
  // that list only complete files.
  particles_.push_back({time, pf});
  contacts_.push_back({time, cf});
  walls_.push_back({time, wf});
  write_pvd(pvd_path("particles"), particles_);
  write_pvd(pvd_path("contacts"), contacts_);
  write_pvd(pvd_path("walls"), walls_);
  if (!sf.empty()) {
    surfaces_.push_back({time, sf});
    write_pvd(pvd_path("surfaces"), surfaces_);
  }
  ++next_;
  return i;
}

}  // namespace grains::dem
