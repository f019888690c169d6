# The studio: its routes as a library (the tests drive it in-process), the server binary, and
# the front end bundled from web/ by esbuild into <build>/web.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(anthesis_studio STATIC server.cpp data_folders.cpp jobs.cpp api_model.cpp api_structure.cpp api_files.cpp api_jobs.cpp api_ct.cpp api_photo.cpp)
target_include_directories(anthesis_studio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(anthesis_studio PUBLIC anthesis::core PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  PRIVATE anthesis_warnings anthesis_driver_code anthesis::procedural anthesis::io anthesis::render anthesis::solid anthesis::structure anthesis::ct anthesis::photo anthesis::volume)
target_compile_definitions(anthesis_studio PRIVATE ANTHESIS_VERSION="${PROJECT_VERSION}")

add_executable(anthesis-studio main.cpp)
target_link_libraries(anthesis-studio PRIVATE anthesis_warnings anthesis_driver_code anthesis_studio CLI11::CLI11)

# The front end: plain ES modules in web/src, bundled with three.js into one file, so the
# studio needs no network and no import map at run time.
set(ANTHESIS_WEB_OUT ${CMAKE_BINARY_DIR}/web)
file(GLOB ANTHESIS_WEB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/web/src/*)
set(ESBUILD ${PROJECT_SOURCE_DIR}/web/node_modules/.bin/esbuild)
if(EXISTS ${ESBUILD})
  add_custom_command(OUTPUT ${ANTHESIS_WEB_OUT}/studio.js ${ANTHESIS_WEB_OUT}/index.html
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ANTHESIS_WEB_OUT}
    COMMAND ${ESBUILD} ${PROJECT_SOURCE_DIR}/web/src/main.js --bundle --format=esm --minify --log-level=warning
            --outfile=${ANTHESIS_WEB_OUT}/studio.js
    COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/web/src/index.html ${PROJECT_SOURCE_DIR}/web/src/studio.css ${ANTHESIS_WEB_OUT}
    DEPENDS ${ANTHESIS_WEB_SOURCES}
    COMMENT "Bundling the studio's front end")
  add_custom_target(studio_web ALL DEPENDS ${ANTHESIS_WEB_OUT}/studio.js ${ANTHESIS_WEB_OUT}/index.html)
  add_dependencies(anthesis-studio studio_web)
else()
  message(WARNING "web/node_modules is missing (scripts/install-deps installs it): the studio is built without its front end")
endif()
