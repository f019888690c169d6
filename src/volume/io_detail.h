#pragma once
/// Readers and writers behind volume_io.h, one file per library (ITK, libtiff). Writers write
/// to the path they are given; volume_io.cpp hands them a staging folder and renames.
#include <string>
#include <vector>

#include "volume/volume_io.h"

namespace anthesis::volume::detail {

AnyVolume read_itk(const std::string& path, VolumeFileInfo& info);
/// Throws FormatError (or InputError for a size over kMaxVoxels) for a MetaImage header whose
/// counts MetaIO would trust: NDims outside 1-4, DimSize not NDims whole numbers, too many
/// channels (header_check.cpp).
void check_metaimage_header(const std::string& path);
/// Throws FormatError for a NIfTI-1 (or Analyze) header whose voxel sizes or orientation are not
/// finite numbers: ITK builds a matrix of them and vnl aborts the process on one.
void check_nifti_header(const std::string& path);
void write_itk(const AnyVolume& v, const std::string& path, bool compress,
               const std::vector<std::pair<std::string, std::string>>& keys = {});
AnyVolume read_dicom_series(const std::string& folder, VolumeFileInfo& info);
void write_dicom_series(const AnyVolume& v, const std::string& folder);
/// True when the folder holds at least one file that GDCM recognises as DICOM.
bool folder_has_dicom(const std::string& folder);

AnyVolume read_tiff(const std::string& path, VolumeFileInfo& info);
/// Each path one slice (k = 0, 1, ...), in the order given.
AnyVolume read_tiff_slices(const std::vector<std::string>& paths, VolumeFileInfo& info);
void write_tiff(const AnyVolume& v, const std::string& path, bool compress);
/// Writes slice k of the volume to `folder`/slice_NNNN.tif.
void write_tiff_slices(const AnyVolume& v, const std::string& folder, bool compress);

}  // namespace anthesis::volume::detail
