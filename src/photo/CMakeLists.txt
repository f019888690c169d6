# OpenCV's core, imgproc and photo (inpainting) from Debian (libopencv-core-dev,
# libopencv-imgproc-dev, libopencv-photo-dev), which ship
# no CMake package of their own without the rest of OpenCV: found by header and library.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_CORE_LIBRARY NAMES opencv_core REQUIRED)
find_library(OPENCV_IMGPROC_LIBRARY NAMES opencv_imgproc REQUIRED)
find_library(OPENCV_PHOTO_LIBRARY NAMES opencv_photo REQUIRED)
anthesis_module(photo
  SOURCES opencv_bridge.cpp segment.cpp petals.cpp cone.cpp analysis.cpp revolution.cpp surface_fit.cpp occlusion.cpp petal_mesh.cpp petal_texture.cpp reconstruct.cpp
  PUBLIC anthesis::flower
  PRIVATE nlohmann_json::nlohmann_json TBB::tbb ${OPENCV_PHOTO_LIBRARY} ${OPENCV_IMGPROC_LIBRARY} ${OPENCV_CORE_LIBRARY})
target_include_directories(anthesis_photo SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
