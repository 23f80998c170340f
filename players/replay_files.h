// A replay's rows on disk as segment files beside a resume file, so that a checkpoint writes
// only the rows added since the previous one instead of the whole buffer (a 300 k replay of
// 390-float states is about 1 GB). Stored rows never change (players/replay_buffer.h), so a
// segment, once written, stays valid until the ring overwrites its rows.
//
//   <dir>/<stem>.replay/rows_<first>.bin   rows [first, first + count) by order of addition,
//                                          all in one pass of the ring; magic, first, count,
//                                          obs_dim, then the row columns
//
// The resume file holds the index (each segment's first row, count and checksum) and is the
// only root: a checkpoint writes the new segment, then the resume file naming it, and only
// then deletes the segments the new index no longer names. A kill at any moment leaves the
// previous resume file with every segment it names; a segment written after it is an orphan
// that the next checkpoint overwrites or deletes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "players/replay_buffer.h"

namespace uavarena {

class ReplayFiles {
 public:
  // The segment directory of resume file `resume_path`: "<dir>/<stem>.replay".
  static std::string dir_for(const std::string& resume_path);

  // Writes the rows added since the last write to the same directory (all stored rows the
  // first time, or for another directory) as new segment files (two when they wrap around
  // the ring), drops from the index the segments that hold no stored row, and returns the
  // index to keep in the resume file. Throws FileError naming a file that cannot be written.
  std::string write(const ReplayBuffer& replay, const std::string& resume_path);
  // Once the resume file holding the last index is durable: deletes the segment files of the
  // directory that the index does not name. Best effort (a leftover is deleted next time).
  void prune() const;

  // Fills the rows of `replay` (whose state is restored) from the segments of `index`, read
  // from the directory of `resume_path`, checking each file's checksum and header and that
  // the segments cover every stored row. Throws std::runtime_error naming the file on a
  // missing, truncated or corrupt segment. On success this object describes that directory.
  void read(const std::string& index, const std::string& resume_path, ReplayBuffer& replay);

 private:
  struct Segment {
    int64_t first = 0, count = 0;
    uint64_t checksum = 0;
  };
  static std::string file_name(int64_t first);

  std::string dir_;
  std::vector<Segment> segments_;  // ascending, contiguous, ending at written_end_
  int64_t written_end_ = 0;        // rows [.., written_end_) are on disk
};

// A 64-bit checksum of a file's bytes (FNV-1a over 8-byte words, then the tail): as strong
// against accidental damage as the byte-wise fnv1a64 and about eight times faster.
uint64_t checksum64(const std::vector<std::string_view>& parts);

}  // namespace uavarena
