# libFuzzer target for the link decoder (-DFIVEBAR_FUZZ=ON, clang only): scripts/fuzz configures,
# builds and runs it. It compiles the codec sources it needs itself, with the fuzzer's
# instrumentation, instead of linking fivebar_core.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FIVEBAR_FUZZ=ON needs clang (configure with CC=clang CXX=clang++), "
    "got ${CMAKE_CXX_COMPILER_ID}")
endif()

set(_link ${PROJECT_SOURCE_DIR}/core/link)
set(FIVEBAR_LINK_CODEC_SOURCES
  ${_link}/byte_io.cpp ${PROJECT_SOURCE_DIR}/core/common/crc32.cpp
  ${PROJECT_SOURCE_DIR}/core/common/hex.cpp ${PROJECT_SOURCE_DIR}/core/common/utf8.cpp
  ${_link}/protocol.cpp ${_link}/error_code.cpp ${_link}/frame.cpp ${_link}/frame_decoder.cpp
  ${_link}/json_text.cpp ${_link}/json_object_reader.cpp ${_link}/controller_state.cpp
  ${_link}/message_codec.cpp ${_link}/session_messages.cpp ${_link}/params_messages.cpp
  ${_link}/control_messages.cpp ${_link}/role_messages.cpp ${_link}/telemetry_messages.cpp ${_link}/message.cpp
  ${_link}/telemetry_gap.cpp ${PROJECT_SOURCE_DIR}/core/common/canonical_json_text.cpp)
# ServerSession and what it needs beyond the codec (the handshake's HMAC through OpenSSL).
set(FIVEBAR_LINK_SESSION_SOURCES
  ${_link}/server_session.cpp ${_link}/error_budget.cpp ${_link}/heartbeat_negotiation.cpp
  ${_link}/challenge_response.cpp ${_link}/hmac_sha256.cpp ${PROJECT_SOURCE_DIR}/core/common/sha256.cpp)
# The codec is compiled once, with coverage instrumentation and the sanitizers; the fuzzer links
# libFuzzer on top, the corpus writer only the sanitizer runtimes.
add_library(fivebar_link_codec_fuzz OBJECT ${FIVEBAR_LINK_CODEC_SOURCES})
target_include_directories(fivebar_link_codec_fuzz PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(fivebar_link_codec_fuzz PUBLIC
  -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer -g)
target_link_libraries(fivebar_link_codec_fuzz PUBLIC nlohmann_json::nlohmann_json
  PRIVATE fivebar_warnings)

add_executable(link_decoder_fuzz link_decoder_fuzz.cpp)
target_link_options(link_decoder_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(link_decoder_fuzz PRIVATE fivebar_link_codec_fuzz fivebar_warnings)

# Writes the seed corpus (valid frames of every message type) that scripts/fuzz starts from.
add_executable(link_fuzz_corpus link_fuzz_corpus.cpp)
target_link_options(link_fuzz_corpus PRIVATE -fsanitize=address,undefined)
target_link_libraries(link_fuzz_corpus PRIVATE fivebar_link_codec_fuzz fivebar_warnings)

# ServerCore/ServerSession driven by arbitrary bytes, timings and answers to its events.
add_library(fivebar_link_session_fuzz OBJECT ${FIVEBAR_LINK_SESSION_SOURCES})
target_link_libraries(fivebar_link_session_fuzz PUBLIC fivebar_link_codec_fuzz OpenSSL::Crypto
  PRIVATE fivebar_warnings)
add_executable(server_session_fuzz server_session_fuzz.cpp)
target_link_options(server_session_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(server_session_fuzz PRIVATE fivebar_link_session_fuzz fivebar_link_codec_fuzz
  fivebar_warnings)
add_executable(server_session_corpus server_session_corpus.cpp)
target_link_options(server_session_corpus PRIVATE -fsanitize=address,undefined)
target_link_libraries(server_session_corpus PRIVATE fivebar_link_codec_fuzz fivebar_warnings)
# The readers' targets (parameter JSON, YAML import, scenario files, lesson files). They link
# the core's libraries; in this build (build/fuzz, clang) the layers that hold the readers --
# common, model, params, io, lesson -- and control (the trajectory of scenario_fuzz) are
# compiled with the fuzzer's coverage instrumentation and the sanitizers, the others plainly.
set(_reader_fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer -g)
foreach(_layer common model params control io lesson)
  target_compile_options(fivebar_${_layer} PRIVATE ${_reader_fuzz_flags})
endforeach()
# Each target links only the layer it reads through: params (parameter JSON), control (the
# scenario's trajectory), io (the YAML import).
set(_lib_params_json_fuzz fivebar_params)
set(_lib_scenario_fuzz fivebar_control)
set(_lib_yaml_import_fuzz fivebar_io)
set(_lib_lesson_fuzz fivebar_lesson)
set(_seed_kind_params_json_fuzz 1)
set(_seed_kind_yaml_import_fuzz 2)
set(_seed_kind_scenario_fuzz 3)
set(_seed_kind_lesson_fuzz 4)
foreach(_target params_json_fuzz yaml_import_fuzz scenario_fuzz lesson_fuzz)
  add_executable(${_target} ${_target}.cpp)
  target_compile_options(${_target} PRIVATE ${_reader_fuzz_flags})
  target_link_options(${_target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(${_target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${_target} PRIVATE ${_lib_${_target}} fivebar_warnings)
  # Its seed corpus writer (reader_fuzz_corpus.cpp, FIVEBAR_FUZZ_SEEDS says which format).
  add_executable(${_target}_corpus reader_fuzz_corpus.cpp)
  target_compile_definitions(${_target}_corpus PRIVATE
    FIVEBAR_FUZZ_SEEDS=${_seed_kind_${_target}} FIVEBAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(${_target}_corpus PRIVATE -fsanitize=address,undefined)
  target_include_directories(${_target}_corpus PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${_target}_corpus PRIVATE ${_lib_${_target}} fivebar_warnings)
endforeach()
