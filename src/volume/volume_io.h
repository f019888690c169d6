#pragma once
/// Volume files: NRRD (.nrrd, .nhdr), NIfTI (.nii, .nii.gz), MetaImage (.mha, .mhd), legacy
/// VTK structured points (.vtk) and DICOM series through ITK; TIFF stacks (one multipage file, or a folder of single-slice files)
/// through libtiff with ImageJ's spacing convention; raw voxels with a JSON sidecar. Spacing,
/// origin and direction are kept wherever the format can hold them (TIFF holds spacing and
/// origin in its ImageJ description, not a direction). Writes go to temporary files that are
/// renamed into place, so a failed write leaves nothing half-written.
#include <string>
#include <utility>

#include "volume/volume.h"

namespace anthesis::volume {

enum class VolumeFormat { nrrd, nifti, metaimage, tiff, tiff_slices, dicom_series, raw, vtk };
std::string to_string(VolumeFormat f);
/// Parses a format name: nrrd, nifti, metaimage, vtk, tiff, tiff-slices, dicom, raw.
VolumeFormat volume_format_from_string(const std::string& s);
/// The format a path names: by extension, or a folder of TIFF slices or DICOM files (for reading,
/// by its contents; for writing, tiff-slices, also for a name without extension). Throws
/// InputError for an unknown extension.
VolumeFormat format_of_path(const std::string& path, bool for_reading);

/// What a file held, beside the volume it read to.
struct VolumeFileInfo {
  VolumeFormat format = VolumeFormat::nrrd;
  std::string stored_type;  ///< the file's voxel type, e.g. "int16" (read as float)
  int64_t files = 1;        ///< files read (slices of a folder)
  std::string note;         ///< what was repaired to read a non-standard file, if anything
};

/// Reads a volume. uint8 and uint16 files stay so; every other scalar type (int16 CT, int32,
/// double) is read as float. A 2D image reads as a one-slice volume. Throws IoError when the
/// file cannot be opened, FormatError naming the file for malformed or unsupported content
/// (colour images, 4D), InputError for sizes over kMaxVoxels.
AnyVolume read_volume(const std::string& path, VolumeFileInfo* info = nullptr);

struct VolumeWriteOptions {
  bool compress = true;  ///< gzip NRRD/MetaImage data, deflate TIFF (a .nii.gz is always gzipped)
  /// Key/value pairs for the header, where the format has them (NRRD "key:=value", MetaImage):
  /// a label volume's names. Other formats drop them.
  std::vector<std::pair<std::string, std::string>> keys = {};
};
/// Writes a volume in the format of the path (format_of_path), or in `format`. DICOM holds
/// integer voxels only (uint8, uint16). A folder output (tiff-slices, dicom) must not exist or
/// be empty.
void write_volume(const AnyVolume& v, const std::string& path, const VolumeWriteOptions& opt = {});
void write_volume(const AnyVolume& v, const std::string& path, VolumeFormat format,
                  const VolumeWriteOptions& opt = {});

}  // namespace anthesis::volume
