#include "players/replay_files.h"

#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "core/atomic_file.h"
#include "players/binary_io.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;
using binary::get;
using binary::put;

constexpr char kSegmentMagic[8] = {'U', 'A', 'V', 'R', 'P', 'L', 'S', '1'};
constexpr size_t kSegmentHeaderBytes = 8 + 3 * sizeof(int64_t);

}  // namespace

uint64_t checksum64(const std::vector<std::string_view>& parts) {
  uint64_t hash = 0xcbf29ce484222325ULL;
  uint64_t word = 0, length = 0;
  size_t filled = 0;  // bytes of `word` taken, across part boundaries
  for (std::string_view part : parts) {
    length += part.size();
    const char* p = part.data();
    size_t n = part.size();
    while (n > 0 && filled != 0) {  // finish a word begun in the previous part
      word |= static_cast<uint64_t>(static_cast<unsigned char>(*p++)) << (8 * filled++);
      --n;
      if (filled == 8) hash = (hash ^ word) * 0x100000001b3ULL, word = 0, filled = 0;
    }
    for (; n >= 8; p += 8, n -= 8) {
      uint64_t w;
      std::memcpy(&w, p, 8);
      hash = (hash ^ w) * 0x100000001b3ULL;
    }
    while (n > 0) {
      word |= static_cast<uint64_t>(static_cast<unsigned char>(*p++)) << (8 * filled++);
      --n;
    }
  }
  if (filled != 0) hash = (hash ^ word) * 0x100000001b3ULL;
  hash = (hash ^ length) * 0x100000001b3ULL;  // so that trailing zero bytes count
  return (hash ^ (hash >> 29)) * 0xbf58476d1ce4e5b9ULL;
}

std::string ReplayFiles::dir_for(const std::string& resume_path) {
  fs::path p(resume_path);
  return (p.parent_path() / (p.stem().string() + ".replay")).string();
}

std::string ReplayFiles::file_name(int64_t first) {
  std::string digits = std::to_string(first);
  return "rows_" + std::string(digits.size() < 12 ? 12 - digits.size() : 0, '0') + digits + ".bin";
}

std::string ReplayFiles::write(const ReplayBuffer& replay, const std::string& resume_path) {
  const std::string dir = dir_for(resume_path);
  if (dir != dir_) {
    dir_ = dir;
    segments_.clear();
    written_end_ = replay.live_first();
  }
  const int64_t live_first = replay.live_first(), end = replay.total_added();
  if (written_end_ < live_first || written_end_ > end) {  // another buffer, or rows lost
    segments_.clear();
    written_end_ = live_first;
  }
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw FileError(dir_ + ": cannot create the replay directory: " + ec.message());
  const int64_t capacity = replay.capacity();
  while (written_end_ < end) {
    const int64_t first = written_end_;
    const int64_t last = std::min(end, (first / capacity + 1) * capacity);  // one ring pass
    std::string header(kSegmentMagic, sizeof kSegmentMagic);
    put<int64_t>(header, first);
    put<int64_t>(header, last - first);
    put<int64_t>(header, replay.obs_dim());
    std::vector<std::string_view> parts{header};
    for (std::string_view block : replay.row_blocks(first, last)) parts.push_back(block);
    write_file_atomic(dir_ + "/" + file_name(first), parts);
    segments_.push_back({first, last - first, checksum64(parts)});
    written_end_ = last;
  }
  while (!segments_.empty() && segments_.front().first + segments_.front().count <= live_first)
    segments_.erase(segments_.begin());

  std::string index;
  put<uint64_t>(index, segments_.size());
  for (const Segment& s : segments_) {
    put<int64_t>(index, s.first);
    put<int64_t>(index, s.count);
    put<uint64_t>(index, s.checksum);
  }
  return index;
}

void ReplayFiles::prune() const {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir_, ec)) {
    const std::string name = entry.path().filename().string();
    bool named = false;
    for (const Segment& s : segments_) named = named || name == file_name(s.first);
    if (!named) fs::remove(entry.path(), ec);
  }
}

void ReplayFiles::read(const std::string& index, const std::string& resume_path,
                       ReplayBuffer& replay) {
  const std::string dir = dir_for(resume_path);
  const char* p = index.data();
  const char* end = index.data() + index.size();
  const uint64_t count = get<uint64_t>(p, end);
  if (count > (1u << 24)) throw std::runtime_error("replay segment count out of range");
  std::vector<Segment> segments(count);
  for (Segment& s : segments) {
    s.first = get<int64_t>(p, end);
    s.count = get<int64_t>(p, end);
    s.checksum = get<uint64_t>(p, end);
  }
  if (p != end) throw std::runtime_error("trailing bytes after the replay segment index");

  // The segments must cover the stored rows [live_first, total_added) without a gap.
  const int64_t live_first = replay.live_first(), total = replay.total_added();
  int64_t covered = segments.empty() ? live_first : segments.front().first;
  if (covered > live_first)
    throw std::runtime_error("replay segments start at row " + std::to_string(covered) +
                             ", after the oldest stored row " + std::to_string(live_first));
  for (const Segment& s : segments) {
    if (s.first != covered || s.count <= 0)
      throw std::runtime_error("replay segments are not contiguous at row " +
                               std::to_string(covered));
    covered += s.count;
  }
  if (covered != total)
    throw std::runtime_error("replay segments end at row " + std::to_string(covered) +
                             ", not at the newest stored row " + std::to_string(total));

  for (const Segment& s : segments) {
    const int64_t from = std::max(s.first, live_first), to = s.first + s.count;
    if (to <= from) continue;  // overwritten by the ring since
    const std::string path = dir + "/" + file_name(s.first);
    std::string bytes;
    try {
      bytes = read_file(path);
    } catch (const FileError&) {
      throw std::runtime_error(path + ": missing (the resume file names it)");
    }
    if (checksum64({bytes}) != s.checksum)
      throw std::runtime_error(path + ": checksum mismatch (corrupt, or not this run's segment)");
    const char* q = bytes.data();
    const char* q_end = bytes.data() + bytes.size();
    if (bytes.size() < kSegmentHeaderBytes ||
        std::memcmp(q, kSegmentMagic, sizeof kSegmentMagic) != 0)
      throw std::runtime_error(path + ": not a replay segment (bad magic)");
    q += sizeof kSegmentMagic;
    if (get<int64_t>(q, q_end) != s.first || get<int64_t>(q, q_end) != s.count ||
        get<int64_t>(q, q_end) != replay.obs_dim())
      throw std::runtime_error(path + ": header does not match the resume file's index");
    // Skip the rows the ring has overwritten since: columns are laid out block by block.
    const std::string_view all(q, q_end - q);
    const size_t n = static_cast<size_t>(s.count), skip = static_cast<size_t>(from - s.first);
    const size_t keep = static_cast<size_t>(to - from);
    const std::vector<size_t> column_bytes = replay.column_bytes();
    size_t expected = 0;
    for (size_t c : column_bytes) expected += c * n;
    if (all.size() != expected)
      throw std::runtime_error(path + ": truncated or padded (" + std::to_string(all.size()) +
                               " row bytes, expected " + std::to_string(expected) + ")");
    std::string kept;
    kept.reserve(expected);
    size_t offset = 0;
    for (size_t c : column_bytes) {
      kept.append(all.substr(offset + c * skip, c * keep));
      offset += c * n;
    }
    const char* k = kept.data();
    replay.read_rows(from, to, k, kept.data() + kept.size());
  }
  dir_ = dir;
  segments_ = std::move(segments);
  written_end_ = total;
}

}  // namespace uavarena
