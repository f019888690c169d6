# lib3mf's pkg-config file asks for -lzip, whose development link Debian's lib3mf-dev does not
# pull in; lib3MF.so carries its own dependency on libzip, so link it directly.
find_library(LIB3MF_LIBRARY NAMES 3MF REQUIRED)
find_path(LIB3MF_INCLUDE_DIR Model/COM/NMR_DLLInterfaces.h PATH_SUFFIXES lib3mf REQUIRED)
anthesis_module(io
  SOURCES gltf_write.cpp gltf_read.cpp obj.cpp ply.cpp stl.cpp threemf.cpp frame.cpp mesh_io.cpp
  PUBLIC anthesis::flower
  PRIVATE TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader ${LIB3MF_LIBRARY})
target_include_directories(anthesis_io SYSTEM PRIVATE ${LIB3MF_INCLUDE_DIR})
