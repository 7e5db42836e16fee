# Warnings for our own targets only (third-party headers are SYSTEM).
add_library(fivebar_warnings INTERFACE)
target_compile_options(fivebar_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>)
