// Atomic output files: every writer of a result file (clouds, JSON, YAML) writes a temporary
// file in the destination's directory and renames it over the final name, so a reader (or a
// resumed sweep) never sees a partial file there, whatever kills the writer.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace quadplan {

// Name of the temporary sibling of `path`: "<dir>/.<name>.tmp<pid>-<n>", unique within the
// process. The pid lets a later run remove leftovers of a killed writer (the bench runner does,
// for its cache: scripts/quadplan_py/runner.py).
std::string atomicTempPath(const std::string& path);

// Writes `path` atomically: write(tmp) fills the temporary file named by atomicTempPath(path)
// and returns "" on success or a one-line reason; then the file is flushed to disk and renamed
// over `path`. On any failure the temporary file is removed, `path` is left as it was, and the
// reason is returned ("" on success). Refuses a directory at `path`.
std::string writeAtomically(const std::string& path,
                            const std::function<std::string(const std::string& tmp)>& write);

// writeAtomically with the given bytes as the content.
std::string writeFileAtomic(const std::string& path, std::string_view bytes);

// True when both paths name the same existing file (same device and inode: catches another
// spelling of the path, a symlink or a hard link). False when either does not exist.
bool sameFile(const std::string& a, const std::string& b);

}  // namespace quadplan
