// VTK image data (.vti): the point-data scalars (or the only point array) are the labels.
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkTypeInt16Array.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt8Array.h>
#include <vtkTypeUInt16Array.h>
#include <vtkTypeUInt32Array.h>
#include <vtkTypeUInt8Array.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLImageDataWriter.h>

#include <cmath>
#include <filesystem>

#include "detail.h"

namespace grains::volume::detail {
namespace {

// Collects VTK's error and warning text for the message, instead of VTK printing it.
struct Messages {
  std::string text;
  static void on_event(vtkObject*, unsigned long, void* client, void* call) {
    auto* m = static_cast<Messages*>(client);
    if (call && m->text.empty()) m->text = static_cast<const char*>(call);
  }
};

// Routes `o`'s errors and warnings into `m`; the returned command must outlive the use of `o`.
vtkSmartPointer<vtkCallbackCommand> listen(vtkObject* o, Messages& m) {
  auto cb = vtkSmartPointer<vtkCallbackCommand>::New();
  cb->SetCallback(&Messages::on_event);
  cb->SetClientData(&m);
  o->AddObserver(vtkCommand::ErrorEvent, cb);
  o->AddObserver(vtkCommand::WarningEvent, cb);
  return cb;
}

std::string first_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  const auto nl = s.rfind('\n');
  if (nl != std::string::npos) s = s.substr(nl + 1);
  // Drop VTK's "vtkClass (0x55...): " prefix: the pointer means nothing to a user.
  if (const auto p = s.find(" (0x"); p != std::string::npos)
    if (const auto q = s.find("): ", p); q != std::string::npos) s = s.substr(q + 3);
  return s;
}

std::optional<SampleType> type_of_vtk(int t) {
  switch (t) {
    case VTK_UNSIGNED_CHAR: return SampleType::U8;
    case VTK_SIGNED_CHAR: case VTK_CHAR: return SampleType::I8;
    case VTK_UNSIGNED_SHORT: return SampleType::U16;
    case VTK_SHORT: return SampleType::I16;
    case VTK_UNSIGNED_INT: return SampleType::U32;
    case VTK_INT: return SampleType::I32;
    default: return std::nullopt;
  }
}

}  // namespace

// VTK's XML parser and pipeline log their own errors to stderr; what matters of them reaches
// the reader's ErrorEvent and goes into our one-line message instead. Restored on scope exit.
struct QuietVtkLog {
  vtkLogger::Verbosity before = vtkLogger::GetCurrentVerbosityCutoff();
  QuietVtkLog() { vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF); }
  ~QuietVtkLog() { vtkLogger::SetStderrVerbosity(before); }
};

LabelVolume read_vti(const std::string& path) {
  const QuietVtkLog quiet;
  vtkNew<vtkXMLImageDataReader> reader;
  Messages msgs;
  const auto cb = listen(reader, msgs);
  if (!reader->CanReadFile(path.c_str())) fail(path, "offset 0: not a VTK XML ImageData file");
  reader->SetFileName(path.c_str());
  reader->Update();
  if (reader->GetErrorCode() != 0 || !msgs.text.empty())
    fail(path, "cannot be read: " + (msgs.text.empty() ? std::string("VTK reader error") : first_line(msgs.text)));
  vtkImageData* img = reader->GetOutput();
  int ext[6];
  img->GetExtent(ext);
  LabelVolume v;
  v.path = path;
  v.dims = {ext[1] - ext[0] + 1, ext[3] - ext[2] + 1, ext[5] - ext[4] + 1};
  if (v.dims[0] < 1 || v.dims[1] < 1 || v.dims[2] < 1)
    fail(path, "key WholeExtent: empty extent " + std::to_string(ext[0]) + " " + std::to_string(ext[1]) + " " +
                   std::to_string(ext[2]) + " " + std::to_string(ext[3]) + " " + std::to_string(ext[4]) + " " +
                   std::to_string(ext[5]));
  double sp[3], org[3];
  img->GetSpacing(sp);
  img->GetOrigin(org);
  v.spacing = {sp[0], sp[1], sp[2]};
  v.origin = {org[0] + ext[0] * sp[0], org[1] + ext[2] * sp[1], org[2] + ext[4] * sp[2]};
  vtkPointData* pd = img->GetPointData();
  vtkDataArray* a = pd->GetScalars();
  if (!a && pd->GetNumberOfArrays() == 1) a = pd->GetArray(0);
  if (!a)
    fail(path, "PointData: " + std::to_string(pd->GetNumberOfArrays()) +
                   " arrays and none marked Scalars (the labels must be the point scalars)");
  const std::string name = a->GetName() ? a->GetName() : "";
  const auto type = type_of_vtk(a->GetDataType());
  if (!type)
    fail(path, "PointData array \"" + name + "\": type " + a->GetDataTypeAsString() +
                   " is not supported (labels need an 8/16/32-bit integer type)");
  if (a->GetNumberOfComponents() != 1)
    fail(path, "PointData array \"" + name + "\": " + std::to_string(a->GetNumberOfComponents()) +
                   " components (labels have 1)");
  if (a->GetNumberOfTuples() != v.voxels())
    fail(path, "PointData array \"" + name + "\": " + std::to_string(a->GetNumberOfTuples()) + " values for the " +
                   std::to_string(v.voxels()) + " points of the extent (truncated?)");
  v.file_type = *type;
  v.labels.assign(static_cast<std::size_t>(v.voxels()), 0);
  for (std::int64_t i = 0; i < v.voxels(); ++i) {
    const double x = a->GetComponent(i, 0);
    if (x < 0)
      fail(path, "PointData array \"" + name + "\": value " + std::to_string(static_cast<long long>(x)) +
                     " at point " + std::to_string(i) + " is a negative label");
    v.labels[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(x);
  }
  return v;
}

void write_vti(const LabelVolume& v, const std::string& path, const WriteOptions& o) {
  vtkNew<vtkImageData> img;
  img->SetDimensions(static_cast<int>(v.dims[0]), static_cast<int>(v.dims[1]), static_cast<int>(v.dims[2]));
  img->SetSpacing(v.spacing.x(), v.spacing.y(), v.spacing.z());
  img->SetOrigin(v.origin.x(), v.origin.y(), v.origin.z());
  vtkSmartPointer<vtkDataArray> a;
  switch (o.type) {
    case SampleType::U8: a = vtkSmartPointer<vtkTypeUInt8Array>::New(); break;
    case SampleType::U16: a = vtkSmartPointer<vtkTypeUInt16Array>::New(); break;
    case SampleType::U32: a = vtkSmartPointer<vtkTypeUInt32Array>::New(); break;
    case SampleType::I8: a = vtkSmartPointer<vtkTypeInt8Array>::New(); break;
    case SampleType::I16: a = vtkSmartPointer<vtkTypeInt16Array>::New(); break;
    case SampleType::I32: a = vtkSmartPointer<vtkTypeInt32Array>::New(); break;
  }
  // The range check of the other writers (a label that does not fit the type is an error).
  (void)encode_samples(v, o.type, ByteOrder::Little, path);
  a->SetName("labels");
  a->SetNumberOfComponents(1);
  a->SetNumberOfTuples(v.voxels());
  for (std::int64_t i = 0; i < v.voxels(); ++i) a->SetComponent(i, 0, v.labels[static_cast<std::size_t>(i)]);
  img->GetPointData()->SetScalars(a);
  const std::filesystem::path tmp = temp_beside(path);
  vtkNew<vtkXMLImageDataWriter> w;
  Messages msgs;
  const auto cb = listen(w, msgs);
  w->SetFileName(tmp.c_str());
  w->SetInputData(img);
  w->SetDataModeToAppended();
  w->EncodeAppendedDataOff();
  if (!o.gzip) w->SetCompressorTypeToNone();
  if (w->Write() != 1 || !msgs.text.empty()) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    fail(path, "cannot be written: " + first_line(msgs.text));
  }
  commit(tmp, path);
}

}  // namespace grains::volume::detail
