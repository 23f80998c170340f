// Replay rows in segment files beside the resume file (players/replay_files.h): a checkpoint
// writes only the new rows, drops the segments the ring has overwritten, survives a kill
// between the segment and the resume file, and reports a missing or damaged segment. Also: a
// version-1 resume file (rows inline) still loads.
#include "players/replay_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <set>

#include "core/atomic_file.h"
#include "players/binary_io.h"
#include "players/d3qn.h"
#include "tests/support/temp_dir.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;
using test_support::TempDir;

constexpr int kObs = 5, kActions = 4;

D3QNConfig config() {
  D3QNConfig c;
  c.hidden_sizes = {8};
  c.batch_size = 4;
  c.replay_capacity = 100;
  c.learning_starts = 1000000;  // no updates: the test is about the rows
  return c;
}

// Adds `rows` one-step transitions on one stream, numbered from `from` so that rows differ.
void add_rows(D3QNLearner& learner, int from, int rows) {
  std::vector<float> obs(kObs), next(kObs);
  for (int t = from; t < from + rows; ++t) {
    for (int i = 0; i < kObs; ++i) obs[i] = static_cast<float>(t * 10 + i), next[i] = -obs[i];
    learner.add(0, obs.data(), t % kActions, 0.5f * t, next.data(), t % 9 == 8, t % 9 == 8);
  }
}

std::string replay_bytes(D3QNLearner& learner) {
  std::string out;
  learner.replay().serialize(out);
  return out;
}

std::set<std::string> files_in(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

std::string segment(int64_t first) {
  std::string digits = std::to_string(first);
  return "rows_" + std::string(12 - digits.size(), '0') + digits + ".bin";
}

// A segment of n rows: header (magic + 3 int64) and the six columns.
uintmax_t segment_bytes(int64_t n) {
  return 8 + 24 + n * (2 * kObs * sizeof(float) + sizeof(int32_t) + 2 * sizeof(float) + 1);
}

void expect_loads_to(const std::string& path, D3QNLearner& expected) {
  D3QNLearner fresh(kObs, kActions, config());
  fresh.load_resume(path);
  EXPECT_EQ(fresh.replay().total_added(), expected.replay().total_added());
  EXPECT_EQ(replay_bytes(fresh), replay_bytes(expected));
}

TEST(ReplayFiles, CheckpointsWriteOnlyNewRowsAndDropOverwrittenSegments) {
  TempDir temp;
  const std::string path = temp.sub("resume.bin"), dir = temp.sub("resume.replay");
  EXPECT_EQ(ReplayFiles::dir_for(path), dir);
  D3QNLearner learner(kObs, kActions, config());

  add_rows(learner, 0, 40);
  learner.save_resume(path);
  EXPECT_EQ(files_in(dir), (std::set<std::string>{segment(0)}));
  EXPECT_EQ(fs::file_size(dir + "/" + segment(0)), segment_bytes(40));
  expect_loads_to(path, learner);

  add_rows(learner, 40, 30);  // only these 30 are written
  learner.save_resume(path);
  EXPECT_EQ(files_in(dir), (std::set<std::string>{segment(0), segment(40)}));
  EXPECT_EQ(fs::file_size(dir + "/" + segment(40)), segment_bytes(30));
  expect_loads_to(path, learner);

  // 50 more: the ring (capacity 100) wraps, rows 0..19 are overwritten; the new rows split at
  // the wrap into [70, 100) and [100, 120); rows 20..39 still live in the first segment.
  add_rows(learner, 70, 50);
  learner.save_resume(path);
  EXPECT_EQ(files_in(dir),
            (std::set<std::string>{segment(0), segment(40), segment(70), segment(100)}));
  EXPECT_EQ(fs::file_size(dir + "/" + segment(100)), segment_bytes(20));
  expect_loads_to(path, learner);

  // 100 more: every older row is overwritten and its segment deleted.
  add_rows(learner, 120, 100);
  learner.save_resume(path);
  EXPECT_EQ(files_in(dir), (std::set<std::string>{segment(120), segment(200)}));
  expect_loads_to(path, learner);
}

TEST(ReplayFiles, AKillBetweenTheSegmentAndTheResumeFileKeepsThePreviousCheckpoint) {
  TempDir temp;
  const std::string path = temp.sub("resume.bin"), dir = temp.sub("resume.replay");
  D3QNLearner learner(kObs, kActions, config());
  add_rows(learner, 0, 40);
  learner.save_resume(path, {{"at", 40}});
  const std::string checkpoint_a = read_file(path);
  D3QNLearner at_a(kObs, kActions, config());
  at_a.load_resume(path);

  // The next checkpoint wrote its segment, but the kill came before its resume file landed.
  add_rows(learner, 40, 30);
  learner.save_resume(path, {{"at", 70}});
  write_file_atomic(path, checkpoint_a);
  ASSERT_TRUE(fs::exists(dir + "/" + segment(40)));  // the orphan

  D3QNLearner resumed(kObs, kActions, config());
  EXPECT_EQ(resumed.load_resume(path)["at"], 40);
  EXPECT_EQ(replay_bytes(resumed), replay_bytes(at_a));
  // Continuing writes the same rows again over the orphan, and both checkpoints load.
  add_rows(resumed, 40, 30);
  resumed.save_resume(path, {{"at", 70}});
  expect_loads_to(path, learner);
}

TEST(ReplayFiles, AMissingOrDamagedSegmentIsAFileErrorNamingIt) {
  TempDir temp;
  const std::string path = temp.sub("resume.bin");
  const std::string seg = temp.sub("resume.replay") + "/" + segment(40);
  D3QNLearner learner(kObs, kActions, config());
  add_rows(learner, 0, 40);
  learner.save_resume(path);
  add_rows(learner, 40, 30);
  learner.save_resume(path);
  const std::string good = read_file(seg);

  auto expect_error = [&](const std::string& what) {
    D3QNLearner fresh(kObs, kActions, config());
    try {
      fresh.load_resume(path);
      ADD_FAILURE() << "loaded with a " << what << " segment";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(seg), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_EQ(fresh.replay().size(), 0);  // the learner is left alone
  };
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 1;
  write_file_atomic(seg, flipped);
  expect_error("checksum");
  write_file_atomic(seg, good.substr(0, good.size() - 3));
  expect_error("checksum");
  fs::remove(seg);
  expect_error("missing");
  write_file_atomic(seg, good);
  expect_loads_to(path, learner);
}

// A version-1 resume file held the whole replay inline: rebuild one from a version-2 file
// (same sections, the replay section replaced by the whole buffer, no index).
TEST(ReplayFiles, AVersionOneResumeFileStillLoads) {
  TempDir temp;
  const std::string path = temp.sub("resume.bin");
  D3QNLearner learner(kObs, kActions, config());
  add_rows(learner, 0, 130);  // wrapped
  learner.save_resume(path, {{"loop", 7}});

  const std::string v2 = read_file(path);
  const size_t head = 8 + 4 + 8 + 8;
  const char* p = v2.data() + head;
  const char* end = v2.data() + v2.size();
  std::string payload;
  for (int section = 0; section < 4; ++section)  // header, online, target, optimizer
    binary::put_section(payload, binary::get_section(p, end));
  binary::put_section(payload, replay_bytes(learner));
  std::string v1 = v2.substr(0, 8);
  binary::put<uint32_t>(v1, 1);
  binary::put<uint64_t>(v1, payload.size());
  binary::put<uint64_t>(v1, fnv1a64(payload));
  v1 += payload;
  fs::remove_all(temp.sub("resume.replay"));
  write_file_atomic(path, v1);

  D3QNLearner resumed(kObs, kActions, config());
  EXPECT_EQ(resumed.load_resume(path)["loop"], 7);
  EXPECT_EQ(replay_bytes(resumed), replay_bytes(learner));
  // Its next checkpoint is a version-2 file with every stored row in segments.
  resumed.save_resume(path);
  expect_loads_to(path, learner);
}

TEST(ReplayFiles, TheChecksumDoesNotDependOnHowTheBytesAreSplit) {
  std::string bytes;
  for (int i = 0; i < 1000; ++i) bytes.push_back(static_cast<char>(i * 37));
  const std::string_view all(bytes);
  const uint64_t whole = checksum64({all});
  EXPECT_EQ(checksum64({all.substr(0, 3), all.substr(3, 500), all.substr(503)}), whole);
  EXPECT_EQ(checksum64({all.substr(0, 8), all.substr(8)}), whole);
  std::string changed = bytes;
  changed[999] ^= 1;
  EXPECT_NE(checksum64({changed}), whole);
}

}  // namespace
}  // namespace uavarena

namespace uavarena {
namespace {

// A replay that stores a teacher's label per row (D3QNLearner::use_stored_labels): the label of
// an n-step row is that of its first step; labels survive a checkpoint with segments and a
// resume mid-episode; a label out of the action range is refused; an unlabelled replay keeps
// its six columns (its files do not change).
TEST(ReplayFiles, StoredLabelsFollowTheirRowsThroughACheckpoint) {
  TempDir temp;
  const std::string path = temp.sub("resume.bin");
  D3QNConfig c = config();
  c.n_step = 3;
  D3QNLearner learner(kObs, kActions, c);
  EXPECT_EQ(learner.replay().column_bytes().size(), 6u);
  learner.use_stored_labels();
  EXPECT_EQ(learner.replay().column_bytes().size(), 7u);
  std::vector<float> obs(kObs), next(kObs);
  auto add = [&](D3QNLearner& l, int t) {
    for (int i = 0; i < kObs; ++i) obs[i] = static_cast<float>(t * 10 + i), next[i] = -obs[i];
    l.add(0, obs.data(), t % kActions, 1.0f, next.data(), t % 7 == 6, t % 7 == 6,
          (t * 3 + 1) % kActions);
  };
  for (int t = 0; t < 20; ++t) add(learner, t);  // ends mid-episode: two steps pending
  auto label_of_row_with_first_obs = [](D3QNLearner& l, float first) {
    for (int64_t slot = 0; slot < l.replay().size(); ++slot)
      if (l.replay().row(slot).obs[0] == first) {
        int64_t label = -1;
        l.replay().gather_labels(&slot, 1, &label);
        return label;
      }
    return int64_t{-2};
  };
  for (int t = 0; t < 18; ++t)
    EXPECT_EQ(label_of_row_with_first_obs(learner, t * 10.0f), (t * 3 + 1) % kActions) << t;

  learner.save_resume(path);
  D3QNLearner resumed(kObs, kActions, c);
  resumed.use_stored_labels();
  resumed.load_resume(path);
  EXPECT_EQ(replay_bytes(resumed), replay_bytes(learner));
  for (int t = 20; t < 30; ++t) add(learner, t), add(resumed, t);  // the pending steps too
  EXPECT_EQ(replay_bytes(resumed), replay_bytes(learner));
  for (int t = 18; t < 27; ++t)
    EXPECT_EQ(label_of_row_with_first_obs(resumed, t * 10.0f), (t * 3 + 1) % kActions) << t;

  // A learner without labels cannot read them, and a bad label is refused.
  D3QNLearner unlabelled(kObs, kActions, c);
  EXPECT_THROW(unlabelled.load_resume(path), std::exception);
  EXPECT_THROW(learner.add(0, obs.data(), 0, 0.0f, next.data(), false, false, kActions),
               std::invalid_argument);
  EXPECT_THROW(learner.use_stored_labels(), std::logic_error);  // rows already added
}

}  // namespace
}  // namespace uavarena
