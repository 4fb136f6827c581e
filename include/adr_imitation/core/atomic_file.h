// Writing a file so that readers see the old or the new content, never a part: the one
// atomic-write helper of the package (model files, reports, metric and score CSVs).
#pragma once

#include <string>

namespace adr_imitation::core {

/// Writes `bytes` to `path` atomically and durably: into `<path>.tmp.<pid>` beside it, fsync,
/// rename over `path`, fsync of the directory. First removes the temporaries that writers of
/// the same path left when they died (their process no longer exists). Returns "" on success,
/// otherwise what failed ("cannot create '<tmp>': No space left on device"); the temporary is
/// removed and `path` keeps its old content.
std::string write_file_atomically(const std::string& path, const std::string& bytes);

}  // namespace adr_imitation::core
