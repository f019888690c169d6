# ITK reads and writes NRRD, NIfTI, MetaImage, legacy VTK and DICOM; ITK_USE_FILE registers those IO
# factories (without it no reader is found). ITK's headers stay in itk_io.cpp.
find_package(ITK REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONRRD ITKIONIFTI ITKIOMeta ITKIOVTK ITKIOGDCM)
include(${ITK_USE_FILE})
find_package(TIFF REQUIRED)
find_package(ZLIB REQUIRED)  # a .nii.gz header read before ITK reads it (header_check.cpp)
# OpenVDB ships a find module, not a config file; it also sets BUILD_SHARED_LIBS in this scope.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
anthesis_module(volume
  SOURCES volume.cpp filters.cpp slice.cpp volume_io.cpp itk_io.cpp header_check.cpp tiff_io.cpp level_set.cpp
  PUBLIC anthesis::core
  PRIVATE ${ITK_LIBRARIES} TIFF::TIFF ZLIB::ZLIB OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json)
target_include_directories(anthesis_volume SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
# weigh_rows is built for AVX2 and for the baseline (target_clones): without contraction both
# round alike, so a volume smooths to the same bits on every processor.
# The distance transform's square roots are vector instructions only when sqrt need not set errno
# (nothing in Anthesis reads errno).
set_source_files_properties(filters.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
# oneTBB's concurrent_hash_map (the accessor registry of OpenVDB's trees) marks buckets with small
# integers cast to node pointers, which UBSan's alignment check reports. Instantiated here, those
# functions also serve libopenvdb itself, so the check is off in this file alone.
if(ANTHESIS_SANITIZE)
  set_source_files_properties(level_set.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=alignment)
endif()
# ITK brings its own copy of Eigen, which cannot share a unity unit with the system's.
set_source_files_properties(itk_io.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
