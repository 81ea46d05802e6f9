// Read-back through VTK's XML readers (see read_vtk_xml in grains/demio/vtk_output.h).
#include <stdexcept>
#include <string>

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPointSet.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "grains/demio/vtk_output.h"

namespace grains::dem {

namespace fs = std::filesystem;

namespace {

// Collects the reader's error messages instead of letting VTK print them, so a broken file
// becomes one exception naming the file.
void on_error(vtkObject*, unsigned long, void* client, void* call) {
  auto* msg = static_cast<std::string*>(client);
  if (!msg->empty()) *msg += "; ";
  *msg += call ? static_cast<const char*>(call) : "unknown VTK error";
}

void copy_arrays(vtkFieldData* fd, std::vector<VtkArray>& out) {
  for (int i = 0; i < fd->GetNumberOfArrays(); ++i) {
    vtkDataArray* a = fd->GetArray(i);
    if (!a) continue;  // string/variant arrays: we write none
    VtkArray r;
    r.name = a->GetName() ? a->GetName() : "";
    r.components = a->GetNumberOfComponents();
    r.type = a->GetDataTypeAsString();
    for (int c = 0; c < r.components; ++c)
      if (const char* n = a->GetComponentName(c)) {
        r.component_names.resize(static_cast<std::size_t>(r.components));
        r.component_names[static_cast<std::size_t>(c)] = n;
      }
    const vtkIdType nt = a->GetNumberOfTuples();
    r.values.resize(static_cast<std::size_t>(nt * r.components));
    for (vtkIdType t = 0; t < nt; ++t)
      for (int c = 0; c < r.components; ++c)
        r.values[static_cast<std::size_t>(t * r.components + c)] = a->GetComponent(t, c);
    out.push_back(std::move(r));
  }
}

template <class Reader>
void read_with(const fs::path& path, VtkDataset& out) {
  vtkNew<Reader> reader;
  std::string errors;
  vtkNew<vtkCallbackCommand> cb;
  cb->SetCallback(on_error);
  cb->SetClientData(&errors);
  reader->AddObserver(vtkCommand::ErrorEvent, cb);
  if (!reader->CanReadFile(path.string().c_str()))
    throw std::runtime_error(path.string() + ": VTK's " + reader->GetClassName() + " cannot read it");
  reader->SetFileName(path.string().c_str());
  reader->Update();
  if (!errors.empty()) throw std::runtime_error(path.string() + ": " + errors);
  vtkPointSet* ds = reader->GetOutput();
  if (!ds) throw std::runtime_error(path.string() + ": VTK read no data set");
  if (vtkPoints* p = ds->GetPoints()) {
    out.points.resize(static_cast<std::size_t>(p->GetNumberOfPoints()));
    for (vtkIdType i = 0; i < p->GetNumberOfPoints(); ++i) p->GetPoint(i, out.points[static_cast<std::size_t>(i)].data());
  }
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < ds->GetNumberOfCells(); ++c) {
    ds->GetCellPoints(c, ids);
    std::vector<std::int64_t> cell(static_cast<std::size_t>(ids->GetNumberOfIds()));
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) cell[static_cast<std::size_t>(k)] = ids->GetId(k);
    out.cells.push_back(std::move(cell));
    out.cell_types.push_back(ds->GetCellType(c));
  }
  copy_arrays(ds->GetPointData(), out.point_data);
  copy_arrays(ds->GetCellData(), out.cell_data);
}

const VtkArray* find(const std::vector<VtkArray>& v, const std::string& name) {
  for (const auto& a : v)
    if (a.name == name) return &a;
  return nullptr;
}

}  // namespace

const VtkArray* VtkDataset::point_array(const std::string& name) const { return find(point_data, name); }
const VtkArray* VtkDataset::cell_array(const std::string& name) const { return find(cell_data, name); }

VtkDataset read_vtk_xml(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw std::runtime_error(path.string() + ": no such file");
  VtkDataset out;
  const std::string ext = path.extension().string();
  if (ext == ".vtu")
    read_with<vtkXMLUnstructuredGridReader>(path, out);
  else if (ext == ".vtp")
    read_with<vtkXMLPolyDataReader>(path, out);
  else
    throw std::runtime_error(path.string() + ": expected a .vtu or .vtp file");
  return out;
}

}  // namespace grains::dem
