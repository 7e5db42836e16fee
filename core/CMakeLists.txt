# The Qt-free core, one static library per folder. Each links only the layers below it:
#
#   common  <-  model  <-  params  <-  control  <-  analysis, sim  <-  io  <-  tune
#   common  <-  link
#
# common: errors, byte strings, hashing (SHA-256), hex, UTF-8, CRC-32, canonical JSON;  model: FIVEBAR (eq. 1-8);
# params: the parameter set, its schema, validation, JSON, presets;  control: trajectories,
# design and anti-windup (eq. 9-25);  analysis: frequency domain;  sim: plants, simulation,
# traces, metrics;  io: files (parameter files, scenario files, traces, exports);  tune: sweeps,
# overload maps and the tuner (issue #18);  link: the controller protocol (no sockets).
#
# The layering is enforced by the compiler, not only by the link order: a library sees the
# headers of its own folder and of the folders below it and no others. Each layer's headers are
# staged under ${CMAKE_CURRENT_BINARY_DIR}/layers/<layer>/core/<layer> (a symbolic link to the
# source folder), and a library's include path holds its own stage and, through its links, the
# stages of the layers below; an include that runs upward ("core/io/..." from core/control) is
# then "No such file or directory". tests/layers checks that it stays so.
set(FIVEBAR_LAYER_STAGE ${CMAKE_CURRENT_BINARY_DIR}/layers)

# fivebar_layer(NAME [LINKS lower layers...] [DEPS third-party targets...])
function(fivebar_layer name)
  cmake_parse_arguments(L "" "" "LINKS;DEPS" ${ARGN})
  set(stage ${FIVEBAR_LAYER_STAGE}/${name})
  file(MAKE_DIRECTORY ${stage}/core)
  if(NOT EXISTS ${stage}/core/${name})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${name} ${stage}/core/${name} SYMBOLIC)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "fuzz")
  if(sources)
    add_library(fivebar_${name} STATIC ${sources})
    target_include_directories(fivebar_${name} PUBLIC ${stage})
    target_link_libraries(fivebar_${name} PUBLIC ${L_LINKS} ${L_DEPS} PRIVATE fivebar_warnings)
  else()
    add_library(fivebar_${name} INTERFACE)
    target_include_directories(fivebar_${name} INTERFACE ${stage})
    target_link_libraries(fivebar_${name} INTERFACE ${L_LINKS} ${L_DEPS})
  endif()
endfunction()

fivebar_layer(common DEPS OpenSSL::Crypto nlohmann_json::nlohmann_json)
fivebar_layer(model LINKS fivebar_common DEPS Eigen3::Eigen)
fivebar_layer(params LINKS fivebar_model DEPS nlohmann_json::nlohmann_json)
fivebar_layer(control LINKS fivebar_params)
fivebar_layer(analysis LINKS fivebar_control)
fivebar_layer(sim LINKS fivebar_control DEPS PkgConfig::BULLET Threads::Threads)
fivebar_layer(io LINKS fivebar_sim fivebar_analysis DEPS yaml-cpp)
# The c export's reference implementation, a C file, embedded into core/io/export_c.cpp.
fivebar_embed_file(fivebar_io ${PROJECT_SOURCE_DIR}/resources/export/fivebar_aw_reference.c
  kFivebarAwReferenceC STRIP_THROUGH "the export starts on the next line")
fivebar_layer(tune LINKS fivebar_io DEPS Threads::Threads)
fivebar_layer(link LINKS fivebar_common DEPS nlohmann_json::nlohmann_json)

# Everything above, for the programs, the studio and the tests.
add_library(fivebar_core INTERFACE)
target_link_libraries(fivebar_core INTERFACE fivebar_tune fivebar_link)
# The programs and tests above the core also include their own folders (app/, tests/, ui/)
# from the repository root.
target_include_directories(fivebar_core INTERFACE ${PROJECT_SOURCE_DIR})
