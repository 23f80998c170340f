// Atomic file output: every file uavarena writes goes through here, so a kill or a full disk
// never leaves a half-written result. Data goes to a temporary file in the same directory,
// is flushed and fsync'ed, then renamed over the target (rename is atomic on POSIX).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/file_error.h"

namespace uavarena {

// Writes `contents` to `path` atomically (and syncs the directory, so the rename is durable).
// Throws FileError naming the path on failure; the previous content of `path`, if any, is
// left untouched and no temporary file is left behind.
void write_file_atomic(const std::string& path, const std::string& contents);
// The same for a file made of several pieces of memory, written in order without first
// copying them into one string (the replay's row blocks).
void write_file_atomic(const std::string& path, const std::vector<std::string_view>& parts);

// Reads a whole file. Throws FileError naming the path when it is missing or unreadable.
std::string read_file(const std::string& path);

// Appends one line (a newline is added) and flushes it to disk, for logs that grow record by
// record (train.csv, evals.csv). A record is either wholly present or, after a kill, a final
// line without its newline, which readers must drop (see drop_partial_last_line). A failed
// write (a full disk) is cut back off before the FileError is thrown.
void append_line_durable(const std::string& path, const std::string& line);

// Truncates a log written by append_line_durable to its last complete line. Returns the
// number of complete lines kept.
size_t drop_partial_last_line(const std::string& path);

// Creates a directory and its parents; fails with FileError if it cannot be created or is
// not writable (checked by creating and removing a probe file).
void ensure_writable_dir(const std::string& dir);

// For an output file: its directory exists and is writable (a probe file is written and
// removed), so a command can fail before any work instead of at its final write.
void ensure_writable_parent(const std::string& file);

}  // namespace uavarena
