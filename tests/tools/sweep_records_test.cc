// The sweep's episode log read back: duplicates dropped, corrupt lines named by file and line,
// records of another configuration refused.
#include "tools/sweep_records.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tools/input_error.h"

namespace roverloop {
namespace {

namespace fs = std::filesystem;

// one configuration, seeds 0..2
SweepSpec spec() {
  SweepSpec s;
  s.file = "s.yaml";
  s.configs = {{0, "base.yaml", {{"nav.avoid.ttc_threshold_s", "3"}}, "abc123"}};
  s.seeds = {0, 1, 2};
  s.axes = {"nav.avoid.ttc_threshold_s"};
  return s;
}

std::string record(int seed, const std::string& outcome = "success",
                   const std::string& hash = "abc123") {
  SweepEpisode e{seed, 0, seed};
  return nlohmann::json(
             {{"index", e.index},
              {"key", e.key()},
              {"config", 0},
              {"seed", seed},
              {"outcome", outcome},
              {"config_hash", hash},
              {"metrics", {{"distance_m", 1.0}, {"speed_m_per_h", 2.0}, {"path_ratio", 1.0}}}})
             .dump() +
         "\n";
}

std::string error_of(const std::string& text) {
  try {
    check_episode_log(spec(), parse_episode_log(text, "episodes.jsonl"), "episodes.jsonl");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(EpisodeLog, ADuplicatedLineCountsOnce) {
  const EpisodeLog log =
      parse_episode_log(record(0) + record(1) + record(1) + record(2, "collision"), "e.jsonl");
  EXPECT_EQ(log.records.size(), 3u);
  EXPECT_EQ(log.duplicates, 1u);
  EXPECT_EQ(log.lines, (std::vector<size_t>{1, 2, 4}));
  const std::string csv = summary_csv(spec(), log.records);
  // 3 episodes, 2 successes: 0.6667 (with 4 it would read 0.7500)
  EXPECT_NE(csv.find(",3,0.6667,"), std::string::npos) << csv;
}

TEST(EpisodeLog, ATornLastLineIsCutAndACorruptLineIsNamedByFileAndLine) {
  const std::string torn = "{\"index\": 1, \"ke";
  const EpisodeLog log = parse_episode_log(record(0) + torn, "e.jsonl");
  EXPECT_EQ(log.records.size(), 1u);
  EXPECT_EQ(log.torn_bytes, torn.size());

  std::string e = error_of(record(0) + "garbage\n" + record(2));
  EXPECT_NE(e.find("episodes.jsonl:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("delete this line"), std::string::npos) << e;
  e = error_of(record(0) + "{\"key\": \"c0000-s0001\"}\n");
  EXPECT_NE(e.find("episodes.jsonl:2:"), std::string::npos) << e;
  std::string bad_metrics = record(1);
  bad_metrics.replace(bad_metrics.find("1.0"), 3, "\"x\"");
  e = error_of(record(0) + bad_metrics);
  EXPECT_NE(e.find("episodes.jsonl:2:"), std::string::npos) << e;
}

TEST(EpisodeLog, ARecordOfAnotherConfigurationOrSweepIsRefused) {
  EXPECT_EQ(error_of(record(0) + record(1)), "");
  std::string e = error_of(record(0) + record(1, "success", "fff999"));
  EXPECT_NE(e.find("episodes.jsonl:2: episode c0000-s0001 ran with another configuration"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("base.yaml"), std::string::npos) << e;
  e = error_of(record(7));  // seed 7 is not in this sweep
  EXPECT_NE(e.find("another sweep"), std::string::npos) << e;
}

TEST(EpisodeLog, RepairRewritesTheFileWithoutDuplicatesOrTheTornLine) {
  const fs::path d = fs::path(testing::TempDir()) / "roverloop_episode_log";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "a.jsonl") << record(0) << record(0) << record(1);
  EXPECT_EQ(read_episode_log(d / "a.jsonl", true).duplicates, 1u);
  EXPECT_EQ(read_episode_log(d / "a.jsonl", false).duplicates, 0u);
  std::ofstream(d / "b.jsonl") << record(0) << "{\"ind";
  EXPECT_EQ(read_episode_log(d / "b.jsonl", true).torn_bytes, 5u);
  EXPECT_EQ(fs::file_size(d / "b.jsonl"), record(0).size());
  EXPECT_TRUE(read_episode_log(d / "missing.jsonl", true).records.empty());
}

}  // namespace
}  // namespace roverloop
