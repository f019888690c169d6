anthesis_module(io
  SOURCES gltf.cpp obj.cpp ply.cpp stl.cpp mesh_io.cpp
  PUBLIC anthesis::flower
  PRIVATE TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader)
