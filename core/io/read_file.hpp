#pragma once
// The one reader of every file the project reads: parameter files, scenario files, export files
// given to `fivebar import`, the studio's files and autosave, and lesson files. A file is read
// only when it is a regular file of at most a bounded size, so that no input can make a reader
// block (a FIFO, a terminal), read without end (/dev/zero, a file that keeps growing) or fill
// the memory. The parsers above it (core/params/param_json.hpp, core/io/export.hpp) bound the
// nesting.
//
// How: open(O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC) (opening a FIFO does not wait for a
// writer, a terminal does not become the controlling one), fstat on the descriptor (not the
// path, so the file checked is the file read), refusal of anything but a regular file, refusal
// of a size over the bound before reading, O_NONBLOCK cleared, then reads of at most the bound
// plus one byte (a file grown past the bound since fstat is refused, not read whole).

#include <cstddef>
#include <string>

namespace fivebar {

/// The largest file the project reads: 16 MiB (a parameter set is a few kB; a scenario of
/// 100 000 segments about 10 MB).
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{16} << 20;

/// The whole content of the regular file `path`, of at most `maxBytes` bytes. `what` names the
/// file's role for the messages ("parameter file", "scenario file", "import file").
/// Throws ParamError (bad input, exit 2 in the command line tools), its field the path:
///   - the file cannot be opened: value the system's reason ("No such file or directory");
///   - not a regular file: value "a directory", "a FIFO", "a character device", "a block
///     device", "a socket", detail "the parameter file \"x\" is a directory";
///   - larger than maxBytes (by fstat, or found while reading): bound "at most 16 MiB
///     (16777216 bytes)", value its size.
/// Throws Error (a system failure, exit 1) when read(2) fails on a file that opened.
std::string readBoundedTextFile(const std::string& path, const std::string& what,
                                std::size_t maxBytes = kMaxInputFileBytes);

/// "16 MiB (16777216 bytes)": a byte bound as the messages say it.
std::string byteBoundText(std::size_t bytes);

}  // namespace fivebar
