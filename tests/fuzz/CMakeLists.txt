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
  ${_link}/telemetry_gap.cpp)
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
