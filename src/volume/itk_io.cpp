// NRRD, NIfTI, MetaImage and DICOM through ITK. ITK stays inside this file.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

// Before any ITK header: under Clang it stands in for ITK's GCC-only compiler detection.
#include "volume/itk_clang.h"

#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkImageFileWriter.h>
#include <itkImageIOFactory.h>
#include <itkImageSeriesReader.h>
#include <itkImageSeriesWriter.h>
#include <itkMetaDataObject.h>
#include <itkNumericSeriesFileNames.h>

#include "core/error.h"
#include "volume/io_detail.h"

namespace anthesis::volume::detail {
namespace {

using ItkGrid = itk::ImageBase<3>;
using core::Mat3;

std::string short_message(const itk::ExceptionObject& e) {
  std::string s = e.GetDescription();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

Grid grid_from(const ItkGrid& image) {
  Grid g;
  const auto size = image.GetLargestPossibleRegion().GetSize();
  for (int a = 0; a < 3; ++a) {
    g.dims[static_cast<size_t>(a)] = static_cast<int64_t>(size[static_cast<unsigned>(a)]);
    g.spacing[a] = image.GetSpacing()[static_cast<unsigned>(a)];
    g.origin[a] = image.GetOrigin()[static_cast<unsigned>(a)];
    for (int b = 0; b < 3; ++b) g.direction(a, b) = image.GetDirection()(static_cast<unsigned>(a), static_cast<unsigned>(b));
  }
  return g;
}

template <typename T>
typename itk::Image<T, 3>::Pointer to_itk(const Volume<T>& v) {
  using Image = itk::Image<T, 3>;
  auto image = Image::New();
  typename Image::SizeType size;
  typename Image::SpacingType spacing;
  typename Image::PointType origin;
  typename Image::DirectionType direction;
  for (unsigned a = 0; a < 3; ++a) {
    size[a] = static_cast<itk::SizeValueType>(v.grid.dims[a]);
    spacing[a] = v.grid.spacing[static_cast<int>(a)];
    origin[a] = v.grid.origin[static_cast<int>(a)];
    for (unsigned b = 0; b < 3; ++b) direction(a, b) = v.grid.direction(static_cast<int>(a), static_cast<int>(b));
  }
  image->SetRegions(typename Image::RegionType(size));
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  std::memcpy(image->GetBufferPointer(), v.data.data(), v.data.size() * sizeof(T));
  return image;
}

template <typename T>
Volume<T> from_itk(const itk::Image<T, 3>& image, const std::string& path) {
  Volume<T> v;
  v.grid = grid_from(image);
  try {
    v.grid.check(path);
  } catch (const InputError& e) {
    throw FormatError(e.what());
  }
  v.data.resize(static_cast<size_t>(v.grid.voxel_count()));
  std::memcpy(v.data.data(), image.GetBufferPointer(), v.data.size() * sizeof(T));
  return v;
}

// The file's voxel type in the names TIFF and numpy use (uint8, int16, float...).
std::string type_name(itk::IOComponentEnum c) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::UCHAR: return "uint8";
    case C::CHAR: return "int8";
    case C::USHORT: return "uint16";
    case C::SHORT: return "int16";
    case C::UINT: return "uint32";
    case C::INT: return "int32";
    case C::ULONG: case C::ULONGLONG: return "uint64";
    case C::LONG: case C::LONGLONG: return "int64";
    case C::FLOAT: return "float";
    case C::DOUBLE: return "double";
    default: return itk::ImageIOBase::GetComponentTypeAsString(c);
  }
}

// The file's voxel type, and the Anthesis type it reads to.
VoxelType read_type(itk::IOComponentEnum c) {
  if (c == itk::IOComponentEnum::UCHAR) return VoxelType::u8;
  if (c == itk::IOComponentEnum::USHORT) return VoxelType::u16;
  return VoxelType::f32;
}

void check_header(itk::ImageIOBase& io, const std::string& path) {
  if (io.GetNumberOfComponents() != 1) {
    throw FormatError(path + ": " + std::to_string(io.GetNumberOfComponents()) +
                      " components a voxel; Anthesis reads scalar (grey) volumes only");
  }
  if (io.GetNumberOfDimensions() > 3) {
    bool extra = false;
    for (unsigned d = 3; d < io.GetNumberOfDimensions(); ++d) extra = extra || io.GetDimensions(d) > 1;
    if (extra) throw FormatError(path + ": a " + std::to_string(io.GetNumberOfDimensions()) + "D image; Anthesis reads 3D volumes");
  }
  // ITK inverts the grid's matrix, and vnl aborts the process on a non-finite or singular one
  // (fuzzing: a VTK header's SPACING); such a header is refused first.
  const unsigned dims = std::min(3u, io.GetNumberOfDimensions());
  Mat3 m = Mat3::Identity();
  for (unsigned d = 0; d < dims; ++d) {
    const double sp = io.GetSpacing(d), o = io.GetOrigin(d);
    if (!std::isfinite(sp) || std::abs(sp) < 1e-20 || std::abs(sp) > 1e20 || !std::isfinite(o) || std::abs(o) > 1e20)
      throw FormatError(path + ": the header's spacing or origin along axis " + std::to_string(d) + " is not a usable number");
    const std::vector<double> dir = io.GetDirection(d);
    for (unsigned r = 0; r < std::min<size_t>(3, dir.size()); ++r) {
      if (!std::isfinite(dir[r])) throw FormatError(path + ": the header's direction is not finite");
      m(r, d) = dir[r];
    }
  }
  if (dims == 3 && std::abs(m.determinant()) < 1e-9) throw FormatError(path + ": the header's direction is singular");
  int64_t count = 1;
  for (unsigned d = 0; d < dims; ++d) {
    const auto n = static_cast<int64_t>(io.GetDimensions(d));
    if (n <= 0 || count > kMaxVoxels / n) throw InputError(path + ": the volume is larger than the 2^31 voxels Anthesis accepts");
    count *= n;
  }
}

template <typename T>
AnyVolume read_as(const std::string& path, itk::ImageIOBase* io) {
  using Reader = itk::ImageFileReader<itk::Image<T, 3>>;
  auto reader = Reader::New();
  reader->SetFileName(path);
  reader->SetImageIO(io);
  reader->Update();
  return from_itk<T>(*reader->GetOutput(), path);
}

template <typename T>
AnyVolume read_series_as(const std::vector<std::string>& files, const std::string& folder) {
  using Reader = itk::ImageSeriesReader<itk::Image<T, 3>>;
  auto reader = Reader::New();
  reader->SetImageIO(itk::GDCMImageIO::New());
  reader->SetFileNames(files);
  reader->Update();
  return from_itk<T>(*reader->GetOutput(), folder);
}

// NRRD files in the wild sometimes name a field the way other formats do ("spacing" for
// "spacings"); teem refuses the whole file for it. Such a file is read through a corrected
// detached header that points at the original and skips its header lines.
const std::vector<std::pair<std::string, std::string>> kNrrdAliases = {
    {"spacing", "spacings"}, {"size", "sizes"}, {"dimensions", "dimension"}, {"origin", "space origin"}};

std::string repaired_nrrd_header(const std::string& path, std::string& note) {
  std::ifstream in(path, std::ios::binary);
  std::string line, header;
  int lines = 0;
  bool changed = false;
  while (std::getline(in, line) && lines < 1000) {
    ++lines;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;
    const auto colon = line.find(':');
    if (lines > 1 && line[0] != '#' && colon != std::string::npos) {
      const std::string key = line.substr(0, colon);
      if (key == "data file" || key == "datafile" || key == "line skip" || key == "byte skip") return "";
      for (const auto& [bad, good] : kNrrdAliases) {
        if (key == bad) {
          line = good + line.substr(colon);
          note += (note.empty() ? "" : "; ") + std::string("non-standard NRRD field '") + bad + "' read as '" + good + "'";
          changed = true;
        }
      }
    }
    header += line + "\n";
  }
  if (!changed) return "";
  return header + "data file: " + std::filesystem::absolute(path).string() + "\nline skip: " + std::to_string(lines) + "\n";
}

AnyVolume read_itk_file(const std::string& path, const std::string& shown, VolumeFileInfo& info) {
  if (info.format == VolumeFormat::metaimage) check_metaimage_header(path);
  if (info.format == VolumeFormat::nifti) check_nifti_header(path);
  itk::ImageIOBase::Pointer io =
      itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
  if (!io) throw FormatError(shown + ": not a volume file ITK can read (malformed header?)");
  io->SetFileName(path);
  io->ReadImageInformation();
  check_header(*io, shown);
  info.stored_type = type_name(io->GetComponentType());
  switch (read_type(io->GetComponentType())) {
    case VoxelType::u8: return read_as<uint8_t>(path, io);
    case VoxelType::u16: return read_as<uint16_t>(path, io);
    case VoxelType::f32: return read_as<float>(path, io);
  }
  throw FormatError(shown + ": unreadable");
}

}  // namespace

AnyVolume read_itk(const std::string& path, VolumeFileInfo& info) {
  try {
    return read_itk_file(path, path, info);
  } catch (const itk::ExceptionObject& e) {
    if (info.format == VolumeFormat::nrrd) {
      std::string note;
      const std::string header = repaired_nrrd_header(path, note);
      if (!header.empty()) {
        // A unique temporary header, removed however the read ends.
        static std::atomic<int> counter{0};
        const auto tmp = std::filesystem::temp_directory_path() /
                         ("anthesis-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-repaired.nhdr");
        struct Remove {
          std::filesystem::path p;
          ~Remove() {
            std::error_code ec;
            std::filesystem::remove(p, ec);
          }
        } guard{tmp};
        {
          std::ofstream out(tmp);
          out << header;
          if (!out) throw IoError(tmp.string() + ": cannot write the repaired NRRD header for " + path);
        }
        try {
          AnyVolume v = read_itk_file(tmp.string(), path, info);
          info.note = note;
          return v;
        } catch (const itk::ExceptionObject&) {
          // the repair did not help: report the original error
        }
      }
    }
    throw FormatError(path + ": " + short_message(e));
  }
}

void write_itk(const AnyVolume& v, const std::string& path, bool compress, const std::vector<std::pair<std::string, std::string>>& keys) {
  try {
    std::visit(
        [&](const auto& vol) {
          using T = typename std::decay_t<decltype(vol)>::value_type;
          auto writer = itk::ImageFileWriter<itk::Image<T, 3>>::New();
          writer->SetFileName(path);
          auto image = to_itk(vol);
          for (const auto& [key, value] : keys) itk::EncapsulateMetaData<std::string>(image->GetMetaDataDictionary(), key, value);
          writer->SetInput(image);
          writer->SetUseCompression(compress);
          writer->Update();
        },
        v);
  } catch (const itk::ExceptionObject& e) {
    throw IoError(path + ": " + short_message(e));
  }
}

bool folder_has_dicom(const std::string& folder) {
  auto io = itk::GDCMImageIO::New();
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    if (e.is_regular_file() && io->CanReadFile(e.path().string().c_str())) return true;
  }
  return false;
}

AnyVolume read_dicom_series(const std::string& folder, VolumeFileInfo& info) {
  try {
    auto names = itk::GDCMSeriesFileNames::New();
    names->SetUseSeriesDetails(true);
    names->SetDirectory(folder);
    const auto& uids = names->GetSeriesUIDs();
    if (uids.empty()) throw FormatError(folder + ": no DICOM series in the folder");
    // The series with the most slices, when a folder holds several (a scout and the scan).
    std::vector<std::string> files;
    for (const auto& uid : uids) {
      auto f = names->GetFileNames(uid);
      if (f.size() > files.size()) files = f;
    }
    auto io = itk::GDCMImageIO::New();
    io->SetFileName(files.front());
    io->ReadImageInformation();
    check_header(*io, folder);
    info.stored_type = type_name(io->GetComponentType());
    info.files = static_cast<int64_t>(files.size());
    const auto slice = static_cast<int64_t>(io->GetDimensions(0)) * static_cast<int64_t>(io->GetDimensions(1));
    if (slice > 0 && static_cast<int64_t>(files.size()) > kMaxVoxels / slice) {
      throw InputError(folder + ": " + std::to_string(files.size()) + " slices of " + std::to_string(slice) +
                       " voxels are more than the 2^31 Anthesis accepts");
    }
    // CT slices often carry a rescale slope and intercept; ITK applies them, which turns the
    // stored integers into float values unless the rescale is the identity.
    switch (read_type(io->GetComponentType())) {
      case VoxelType::u8: return read_series_as<uint8_t>(files, folder);
      case VoxelType::u16: return read_series_as<uint16_t>(files, folder);
      case VoxelType::f32: return read_series_as<float>(files, folder);
    }
  } catch (const itk::ExceptionObject& e) {
    throw FormatError(folder + ": " + short_message(e));
  }
  throw FormatError(folder + ": unreadable");
}

void write_dicom_series(const AnyVolume& v, const std::string& folder) {
  if (type_of(v) == VoxelType::f32) {
    throw InputError("DICOM holds integer voxels; convert the float volume to uint8 or uint16 first");
  }
  try {
    std::visit(
        [&](const auto& vol) {
          using T = typename std::decay_t<decltype(vol)>::value_type;
          if constexpr (!std::is_floating_point_v<T>) {
            using Writer = itk::ImageSeriesWriter<itk::Image<T, 3>, itk::Image<T, 2>>;
            auto names = itk::NumericSeriesFileNames::New();
            names->SetStartIndex(0);
            names->SetEndIndex(static_cast<itk::SizeValueType>(vol.grid.dims[2] - 1));
            names->SetIncrementIndex(1);
            names->SetSeriesFormat((std::filesystem::path(folder) / "slice_%04d.dcm").string());
            // As CT Image Storage, so every slice carries its position and orientation (the
            // default, Secondary Capture, has neither and the series reads back unplaced).
            auto io = itk::GDCMImageIO::New();
            auto& dict = io->GetMetaDataDictionary();
            itk::EncapsulateMetaData<std::string>(dict, "0008|0060", "CT");
            itk::EncapsulateMetaData<std::string>(dict, "0008|0016", "1.2.840.10008.5.1.4.1.1.2");
            itk::EncapsulateMetaData<std::string>(dict, "0008|0064", "SYN");
            itk::EncapsulateMetaData<std::string>(dict, "0028|0004", "MONOCHROME2");
            auto writer = Writer::New();
            writer->SetInput(to_itk(vol));
            writer->SetImageIO(io);
            writer->SetFileNames(names->GetFileNames());
            writer->Update();
          }
        },
        v);
  } catch (const itk::ExceptionObject& e) {
    throw IoError(folder + ": " + short_message(e));
  }
}

}  // namespace anthesis::volume::detail
