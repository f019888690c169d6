anthesis_module(render
  SOURCES render.cpp
  PUBLIC anthesis::flower
  PRIVATE TBB::tbb)
# The ray tracer is the inner loop of every simulated photo and render the tests make; under the
# sanitizers it is built at -O2 (still instrumented), where -O1 leaves Eigen's small-vector
# arithmetic as calls.
if(ANTHESIS_SANITIZE)
  target_compile_options(anthesis_render PRIVATE -O2)
endif()
