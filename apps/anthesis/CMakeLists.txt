# One file a command group; CLI11 is included only by them (it is heavy to compile).
add_executable(anthesis main.cpp cli.cpp common.cpp procedural_commands.cpp model_commands.cpp measure_commands.cpp structure_commands.cpp
                        volume_commands.cpp synth_commands.cpp ct_commands.cpp photo_commands.cpp studio_command.cpp)
target_link_libraries(anthesis PRIVATE anthesis_warnings anthesis_driver_code anthesis::procedural anthesis::io
  anthesis::render anthesis::eval anthesis::solid anthesis::structure anthesis::volume anthesis::synth anthesis::ct anthesis::photo CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(anthesis PRIVATE ANTHESIS_VERSION="${PROJECT_VERSION}")
